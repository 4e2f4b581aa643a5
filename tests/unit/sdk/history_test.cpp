// History by time (densereward/history.h): the one rule training, evaluation, MPC and the reward
// service pick a model's history frames by, checked on the timeline each of them has.
#include "densereward/history.h"

#include <gtest/gtest.h>

#include <random>

namespace densereward {
namespace {

using Picks = std::vector<std::size_t>;

// The rule written out by brute force: for each k, the frame at or before `current` closest to
// t - k s, the later one on a tie, the first frame before the start.
Picks brute_force(const std::vector<double>& times, std::size_t current, int history, double stride) {
  Picks out;
  for (int k = history; k >= 1; --k) {
    const double want = times[current] - k * stride;
    std::size_t best = 0;
    for (std::size_t i = 0; i <= current; ++i)
      if (std::abs(times[i] - want) <= std::abs(times[best] - want) + 1e-6) best = i;
    out.push_back(best);
  }
  return out;
}

// A dataset episode at 20 Hz (training, evaluation): 0.2 s is four frames; the start is padded.
TEST(HistoryByTime, TwentyHertzFramesAreFourApartAtTheDefaultStride) {
  const std::vector<double> t = frame_times(40, 0.05);
  EXPECT_EQ(history_frames(t, 10, 2, 0.2), (Picks{2, 6}));
  EXPECT_EQ(history_frames(t, 12, 3, 0.2), (Picks{0, 4, 8}));
  EXPECT_EQ(history_frames(t, 3, 2, 0.2), (Picks{0, 0}));
  EXPECT_EQ(history_frames(t, 10, 0, 0.2), Picks{});
  // 10 Hz data: the same 0.2 s are two frames.
  EXPECT_EQ(history_frames(frame_times(40, 0.1), 10, 2, 0.2), (Picks{6, 8}));
}

// MPC's timeline: the executed past from the end of the settling (0.3 s), then a candidate's own
// frames; the picks depend on times, not on where the timeline starts.
TEST(HistoryByTime, MpcTimelinesPickWhatADatasetOfTheSameTimesPicks) {
  std::vector<double> mpc;
  for (int i = 0; i <= 16; ++i) mpc.push_back(0.3 + i * 0.05);  // two executed 0.4 s steps
  for (int k = 1; k <= 8; ++k) mpc.push_back(mpc[16] + k * 0.05);  // a candidate's motion
  const std::vector<double> dataset = frame_times(mpc.size(), 0.05);
  for (std::size_t current : {std::size_t{3}, std::size_t{8}, std::size_t{16}, mpc.size() - 1})
    EXPECT_EQ(history_frames(mpc, current, 2, 0.2), history_frames(dataset, current, 2, 0.2)) << current;
  // The last candidate frame (0.4 s into the step) sees the step's start and its own middle.
  EXPECT_EQ(history_frames(mpc, mpc.size() - 1, 2, 0.2), (Picks{16, 20}));
}

// Any timeline, as a service client may send: the brute-force rule on random, uneven times.
TEST(HistoryByTime, UnevenTimesFollowTheClosestFrameRule) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> t{0.0};
    for (int i = 0; i < 30; ++i) t.push_back(t.back() + 0.01 * static_cast<double>(rng() % 20));
    const std::size_t current = rng() % t.size();
    const int h = static_cast<int>(rng() % 4);
    const double stride = 0.05 * static_cast<double>(1 + rng() % 6);
    EXPECT_EQ(history_frames(t, current, h, stride), brute_force(t, current, h, stride)) << trial;
  }
  EXPECT_EQ(history_frames(std::vector<double>{0.0, 0.1, 0.2}, 2, 1, 0.15), Picks{1}) << "a tie goes to the later frame";
}

}  // namespace
}  // namespace densereward
