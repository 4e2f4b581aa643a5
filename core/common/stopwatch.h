// Seconds of wall time since a steady-clock instant: what the stage timings of episodes, MPC and
// the benchmarks add up.
#pragma once

#include <chrono>

namespace densereward {

using SteadyClock = std::chrono::steady_clock;

inline double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

}  // namespace densereward
