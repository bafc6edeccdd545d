#pragma once
/// @file cancellation.h
/// A request to stop a long computation (a bake's frames, accurate mode's iterations) from another
/// thread: an artist's Esc, a pipeline's Ctrl+C or SIGTERM. The computation checks it between steps
/// (frames, Levenberg-Marquardt iterations) and throws Cancelled, so that it stops within one step.

#include <atomic>
#include <exception>

namespace shape_manifold {

/// Thrown by a computation whose Cancellation was requested: what it had computed is dropped.
class Cancelled : public std::exception {
 public:
  const char* what() const noexcept override;
};

/// Shared by the thread that runs a computation and any thread that may ask it to stop; may be
/// requested at any time, from any thread. Once requested it stays requested.
class Cancellation {
 public:
  /// Asks every computation given this to stop at its next check.
  void request() noexcept { requested_.store(true, std::memory_order_relaxed); }
  /// Whether request() has been called.
  bool requested() const noexcept { return requested_.load(std::memory_order_relaxed); }
  /// @throws Cancelled if request() has been called.
  void check() const {
    if (requested()) throw Cancelled();
  }

 private:
  std::atomic<bool> requested_{false};
};

/// cancellation->check() where a computation was given one (null: none, nothing to check).
inline void check_cancellation(const Cancellation* cancellation) {
  if (cancellation != nullptr) cancellation->check();
}

}  // namespace shape_manifold
