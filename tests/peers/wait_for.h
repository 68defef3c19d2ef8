// Polling for a condition in tests that wait on other threads or processes.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace cmap::peers::testing {

// Polls `done` every 10 ms for up to `timeout_s`; its last answer.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace cmap::peers::testing
