#pragma once
// Reading a fuzzer's bytes as the values a target needs: bounded integers and doubles, taken from
// the front one at a time; once the bytes run out every value is its lowest (so that any input,
// however short, decodes to something).

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace shape_manifold::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  /// An integer in [low, high].
  int integer(int low, int high) {
    const std::uint32_t range = static_cast<std::uint32_t>(high - low) + 1u;
    return low + static_cast<int>(bits(range > 0xFFFFu ? 4 : range > 0xFFu ? 2 : 1) % range);
  }
  /// A double in [low, high] on a grid of 65536 steps: finite, and exact coincidences are likely.
  double real(double low, double high) { return low + (high - low) * static_cast<double>(bits(2)) / 65535.0; }
  /// Any 8 bytes as a double: NaN, infinities, denormals and extremes included.
  double raw_double() {
    const std::uint64_t word = bits(8);
    double value;
    std::memcpy(&value, &word, sizeof value);
    return value;
  }
  bool empty() const { return size_ == 0; }

 private:
  std::uint64_t bits(int bytes) {
    std::uint64_t word = 0;
    for (int i = 0; i < bytes && size_ > 0; ++i, ++data_, --size_) word = word << 8 | *data_;
    return word;
  }

  const std::uint8_t* data_;
  std::size_t size_;
};

}  // namespace shape_manifold::fuzz
