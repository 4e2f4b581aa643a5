// The trainer's in-memory layout of a candidate group (plugins/scorers/learned/group_frames.h):
// every candidate's every frame comes back byte for byte, and a frame all candidates share is kept
// once (a third of an MPC group at history 2), one that differs in a single byte is not.
#include "group_frames.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

namespace densereward::learned {
namespace {

constexpr std::size_t kPer = 12 * 12 * 3;

// Candidate c's frame f: distinct bytes for every (c, f), except the frames in `shared`, which are
// the same for every candidate.
std::vector<std::vector<std::uint8_t>> frames(std::size_t K, std::size_t F,
                                              const std::vector<std::size_t>& shared) {
  std::vector<std::vector<std::uint8_t>> out;
  for (std::size_t c = 0; c < K; ++c)
    for (std::size_t f = 0; f < F; ++f) {
      const bool same = std::find(shared.begin(), shared.end(), f) != shared.end();
      std::vector<std::uint8_t> px(kPer);
      for (std::size_t i = 0; i < kPer; ++i)
        px[i] = static_cast<std::uint8_t>((same ? 0 : c * 31) + f * 7 + i * 3);
      out.push_back(std::move(px));
    }
  return out;
}

void expect_every_frame_back(const GroupFrames& g, const std::vector<std::vector<std::uint8_t>>& in,
                             std::size_t F) {
  for (std::size_t k = 0; k < in.size(); ++k)
    ASSERT_EQ(std::memcmp(g.frame(k / F, k % F), in[k].data(), kPer), 0)
        << "candidate " << k / F << " frame " << k % F;
}

TEST(GroupFrames, FramesEveryCandidateSharesAreKeptOnceAndAllComeBackExactly) {
  // An MPC group's shape: 28 candidates, two views of history 2; each view's oldest frame (0 and 3)
  // is the decision's start.
  const auto in = frames(28, 6, {0, 3});
  const GroupFrames g(in, 6, kPer);
  expect_every_frame_back(g, in, 6);
  EXPECT_EQ(g.shared_frames(), 2u);
  EXPECT_EQ(g.bytes(), (28u * 4u + 2u) * kPer);  // against 28 x 6 frames stored whole
}

TEST(GroupFrames, AFrameThatDiffersInOneByteForOneCandidateIsKeptPerCandidate) {
  auto in = frames(5, 3, {1});
  in[4 * 3 + 1][kPer - 1] ^= 1;  // the last candidate's frame 1, its last byte
  const GroupFrames g(in, 3, kPer);
  expect_every_frame_back(g, in, 3);
  EXPECT_EQ(g.shared_frames(), 0u);
  EXPECT_EQ(g.bytes(), 15u * kPer);
}

TEST(GroupFrames, OneCandidateSharesEverything) {
  const auto in = frames(1, 4, {});
  const GroupFrames g(in, 4, kPer);
  expect_every_frame_back(g, in, 4);
  EXPECT_EQ(g.bytes(), 4u * kPer);
}

TEST(GroupFrames, FramesThatAreNotWholeCandidatesAreRefused) {
  EXPECT_THROW(GroupFrames(frames(2, 3, {}), 4, kPer), std::invalid_argument);
  auto in = frames(2, 3, {});
  in[2].pop_back();
  EXPECT_THROW(GroupFrames(in, 3, kPer), std::invalid_argument);
}

}  // namespace
}  // namespace densereward::learned
