// Small helpers shared by reward-curve plugins (header-only, so plugins stay SDK-only).
#pragma once

#include <algorithm>
#include <span>
#include <vector>

namespace densereward::curve_math {

// The running maximum of measured progress, clamped to [0, 1]: progress never falls back in the
// label because the measurement jittered (an object settling in the gripper).
inline std::vector<double> running_max(std::span<const double> progress) {
  std::vector<double> out(progress.size());
  double best = 0.0;
  for (size_t t = 0; t < progress.size(); ++t) {
    best = std::max(best, std::clamp(progress[t], 0.0, 1.0));
    out[t] = best;
  }
  return out;
}

// The success curve: running maximum, normalised so that a completed task ends exactly at 1.
inline std::vector<double> success_curve(std::span<const double> progress, bool completed) {
  std::vector<double> out = running_max(progress);
  if (completed && !out.empty() && out.back() > 0.0) {
    const double last = out.back();
    for (double& v : out) v /= last;
  }
  return out;
}

}  // namespace densereward::curve_math
