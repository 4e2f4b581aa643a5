// History frames by time: the one rule by which training, evaluation, MPC and the reward service
// pick the frames a model sees before the current one.
//
// A model with history H and stride s (seconds) sees, before the frame recorded at time t, the
// frames recorded closest to t - H s, ..., t - 2 s, t - s (oldest first); a time before the first
// frame gives the first frame (the start of an episode is padded with it). "Closest" breaks a tie
// (a frame exactly half-way) towards the later frame, and times within 1e-6 s count as equal, so
// that frames recorded at 20 Hz with s = 0.2 s give exactly the frames 4, 8, ... before.
// Because the rule is over recorded times and not frame counts, a model trained on 20 Hz datasets
// sees the same 0.2 s spacing in MPC, whose decision steps are 0.4 s apart.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

namespace densereward {

inline constexpr double kDefaultHistoryStride = 0.2;  // seconds

// Indices into `times` (ascending seconds) of the `history` frames before `current`, oldest first.
inline std::vector<std::size_t> history_frames(std::span<const double> times, std::size_t current, int history,
                                               double stride) {
  std::vector<std::size_t> out;
  if (times.empty() || history <= 0) return out;
  current = std::min(current, times.size() - 1);
  const auto begin = times.begin(), end = times.begin() + static_cast<std::ptrdiff_t>(current) + 1;
  // The last frame recorded at `t` (within the tolerance): of frames with one time, the latest.
  auto last_at = [&](double t) {
    return static_cast<std::size_t>(std::upper_bound(begin, end, t + 1e-6) - begin) - 1;
  };
  for (int k = history; k >= 1; --k) {
    const double want = times[current] - k * stride;
    const auto after = std::upper_bound(begin, end, want + 1e-6);  // the first frame later than `want`
    std::size_t pick;
    if (after == begin) {
      pick = last_at(times[0]);  // before the first frame: the first
    } else if (after == end) {
      pick = current;
    } else {
      const std::size_t before = static_cast<std::size_t>(after - begin) - 1;
      pick = (*after - want) <= (want - times[before]) + 1e-6 ? last_at(*after) : before;
    }
    out.push_back(std::min(pick, current));
  }
  return out;
}

// The times of `n` frames recorded every `dt` seconds from 0 (a dataset episode's frames).
inline std::vector<double> frame_times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}

}  // namespace densereward
