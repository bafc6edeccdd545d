#pragma once
// Shared assertion of the test executables: a call must fail with std::invalid_argument naming the problem.

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace shape_manifold::test {

/// Expects `call` to throw std::invalid_argument whose message contains every one of `parts`.
inline void expect_invalid(const std::function<void()>& call, const std::vector<std::string>& parts) {
  try {
    call();
    ADD_FAILURE() << "no std::invalid_argument thrown";
  } catch (const std::invalid_argument& error) {
    const std::string message = error.what();
    for (const std::string& part : parts) EXPECT_NE(message.find(part), std::string::npos) << message;
  }
}

}  // namespace shape_manifold::test
