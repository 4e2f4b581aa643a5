// The paper's two shaping rules on worked examples.
#include "core/rl/reward_shaping.h"

#include <gtest/gtest.h>

namespace densereward {
namespace {

TEST(PpoShaping, ChunkScoresLandOnTheChunksLastStep) {
  // 12 steps, C = 5, T_max = 100: beta = 0.05; the model is asked at steps 4, 9 and 11.
  EXPECT_EQ(chunk_ends(12, 5), (std::vector<int>{4, 9, 11}));
  std::vector<double> r_sim(12, 0.0);
  r_sim[11] = 1.0;  // sparse success reward
  PpoShaping o;
  const auto r = shape_ppo(r_sim, {0.2, 0.6, 1.0}, o);
  EXPECT_DOUBLE_EQ(o.effective_beta(), 0.05);
  for (int t : {0, 1, 2, 3, 5, 6, 7, 8, 10}) EXPECT_EQ(r[static_cast<size_t>(t)], 0.0) << t;
  EXPECT_DOUBLE_EQ(r[4], 0.05 * 0.2);
  EXPECT_DOUBLE_EQ(r[9], 0.05 * 0.6);
  EXPECT_DOUBLE_EQ(r[11], 1.0 + 0.05 * 1.0);
  EXPECT_THROW(shape_ppo(r_sim, {0.2}, o), std::invalid_argument);
  o.alpha = 2.0;
  o.beta = 0.5;
  EXPECT_DOUBLE_EQ(shape_ppo(r_sim, {0.2, 0.6, 1.0}, o)[11], 2.0 + 0.5);
}

TEST(DsrlShaping, MinusOnePlusModelAndTheFinalSuccessStepAlone) {
  const std::vector<double> m{0.1, 0.4, 0.9};
  EXPECT_EQ(shape_dsrl(m, true), (std::vector<double>{-0.9, -0.6, 0.9}));
  const auto failed = shape_dsrl(m, false);
  EXPECT_NEAR(failed.back(), -0.1, 1e-12);
}

}  // namespace
}  // namespace densereward
