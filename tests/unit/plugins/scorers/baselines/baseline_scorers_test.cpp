// Baseline scorers.
#include <gtest/gtest.h>

#include "densereward/scorer.h"
#include "unit/support/plugin_test_util.h"

namespace densereward {
namespace {

using testing::make_plugin;

TEST(TimeLinearScorer, IsFrameOverLength) {
  auto s = make_plugin<Scorer>("time_linear");
  ScoreInput in;
  in.episode_length = 11;
  in.frame_index = 0;
  EXPECT_DOUBLE_EQ(*s->score(in), 0.0);
  in.frame_index = 5;
  EXPECT_DOUBLE_EQ(*s->score(in), 0.5);
  in.frame_index = 10;
  EXPECT_DOUBLE_EQ(*s->score(in), 1.0);
}

TEST(TimeLinearScorer, UnknownLengthIsAnErrorNotZero) {
  auto s = make_plugin<Scorer>("time_linear");
  ScoreInput in;
  auto r = s->score(in);
  ASSERT_FALSE(r.is_ok());
  EXPECT_NE(r.message().find("episode length"), std::string::npos);
}

TEST(RandomScorer, ReproducibleFromSeedAndInRange) {
  auto a = make_plugin<Scorer>("random", {{"seed", std::int64_t{7}}});
  auto b = make_plugin<Scorer>("random", {{"seed", std::int64_t{7}}});
  auto c = make_plugin<Scorer>("random", {{"seed", std::int64_t{8}}});
  ScoreInput in;
  bool differs = false;
  for (int i = 0; i < 50; ++i) {
    const double x = *a->score(in), y = *b->score(in), z = *c->score(in);
    EXPECT_EQ(x, y);
    EXPECT_GE(x, 0.0);
    EXPECT_LE(x, 1.0);
    differs = differs || x != z;
  }
  EXPECT_TRUE(differs);
}

TEST(ConstantScorer, BatchKeepsOrder) {
  auto s = make_plugin<Scorer>("constant", {{"value", 0.3}});
  std::vector<ScoreInput> inputs(28);
  auto out = s->score_batch(inputs);
  ASSERT_EQ(out.size(), 28u);
  for (const auto& r : out) EXPECT_DOUBLE_EQ(*r, 0.3);
}

}  // namespace
}  // namespace densereward
