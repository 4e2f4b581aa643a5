// The slot plan (core/pipeline/slot_plan.h), which needs no engine: targets, interleaving, seeds,
// shards.
#include "core/pipeline/slot_plan.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/common/errors.h"

namespace densereward {
namespace {

ModeMix mix() { return ModeMix{"test.yaml", {"success", "collision", "miss"}, {2, 1, 1}}; }

TEST(SlotPlan, TargetsSplitByWeightWithLargestRemainders) {
  EXPECT_EQ(mode_targets(mix(), 8, 0, {}), (std::vector<int>{4, 2, 2}));
  EXPECT_EQ(mode_targets(mix(), 5, 0, {}), (std::vector<int>{3, 1, 1}));  // the remainder to the largest share
  EXPECT_EQ(mode_targets(mix(), 0, 3, {}), (std::vector<int>{3, 3, 3}));  // per mode overrides the weights
  EXPECT_EQ(mode_targets(mix(), 4, 0, {"miss"}), (std::vector<int>{0, 0, 4}));
  EXPECT_THROW(mode_targets(mix(), 4, 0, {"fall"}), ConfigError);
}

TEST(SlotPlan, ModesInterleaveEvenlyAndShardsPartitionTheSlots) {
  const std::vector<int> modes = interleave_modes({4, 2, 2});
  // Each next slot to the mode furthest behind its share (ties to the earlier mode).
  EXPECT_EQ(modes, (std::vector<int>{0, 0, 1, 2, 0, 0, 1, 2}));
  std::vector<int> given(3, 0);
  const double share[] = {0.5, 0.25, 0.25};
  for (size_t k = 0; k < modes.size(); ++k) {
    ++given[static_cast<size_t>(modes[k])];
    for (size_t m = 0; m < 3; ++m) EXPECT_LE(std::abs(given[m] - share[m] * (k + 1.0)), 1.0) << "after slot " << k;
  }
  std::set<int> seen;
  for (int k = 0; k < 3; ++k) {
    const SlotPlan p = make_slot_plan({4, 2, 2}, 7, k, 3);
    EXPECT_EQ(p.mode_of, modes);
    for (int s : p.slots) {
      EXPECT_EQ(s % 3, k);
      EXPECT_TRUE(seen.insert(s).second) << "slot " << s << " in two shards";
    }
  }
  EXPECT_EQ(seen.size(), modes.size());
}

TEST(SlotPlan, ASlotsSeedsDependOnTheSlotAndRetryOnly) {
  const SlotPlan p = make_slot_plan({2}, 11, 0, 1);
  EXPECT_EQ(p.seed_of(1, 2), derive_seed(kEpisodeSeedDomain, 11, 1, 2));
  EXPECT_EQ(make_slot_plan({2}, 11, 1, 2).seed_of(1, 2), p.seed_of(1, 2));  // the same in any shard
  EXPECT_LT(p.seed_of(7, 999), std::uint64_t{1} << kDerivedSeedBits);     // exact as a JSON double
}

// The leak issue 20 found: with seed + 1000 s + r, run seed 1's slot 100 was run seed 100001's
// slot 0. Hashed seeds of runs with nearby, offset or equal-looking seeds never meet.
TEST(SlotPlan, RunsOfDifferentSeedsShareNoEpisodeSeed) {
  std::set<std::uint64_t> seen;
  size_t n = 0;
  for (std::uint64_t run : {0ULL, 1ULL, 2ULL, 1001ULL, 100001ULL, 119001ULL})
    for (int s = 0; s < 200; ++s)
      for (int r = 0; r < 5; ++r, ++n) seen.insert(make_slot_plan({1}, run, 0, 1).seed_of(s, r));
  EXPECT_EQ(seen.size(), n);
}

}  // namespace
}  // namespace densereward
