// The paper's two shaping rules on worked examples.
#include "core/rl/reward_shaping.h"

#include <gtest/gtest.h>

#include <algorithm>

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

// The step-at-a-time forms the RL environment uses give the whole-episode shaping step by step.
TEST(StepRewards, AgreeWithTheWholeEpisodeShaping) {
  const std::vector<double> r_sim{0, 0, 0, 0, 0, 0, 0, 1}, model{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  PpoShaping o;
  o.chunk = 3;
  o.max_steps = 8;
  const std::vector<int> ends = chunk_ends(8, 3);  // 2, 5, 7
  std::vector<double> at_ends;
  for (int t : ends) at_ends.push_back(model[static_cast<size_t>(t)]);
  const std::vector<double> whole = shape_ppo(r_sim, at_ends, o);
  for (int t = 0; t < 8; ++t) {
    const bool end = ends_chunk(t, 3, t == 7);
    EXPECT_EQ(end, std::find(ends.begin(), ends.end(), t) != ends.end()) << t;
    const double step = ppo_step_reward(r_sim[static_cast<size_t>(t)], end ? std::optional<double>(model[static_cast<size_t>(t)]) : std::nullopt, o);
    EXPECT_DOUBLE_EQ(step, whole[static_cast<size_t>(t)]) << t;
  }
  EXPECT_DOUBLE_EQ(whole[7], 1.0 + 3.0 / 8 * 0.8);
  const std::vector<double> dsrl = shape_dsrl(model, true);
  for (size_t t = 0; t < model.size(); ++t) EXPECT_DOUBLE_EQ(dsrl_step_reward(model[t], t + 1 == model.size()), dsrl[t]);
  EXPECT_THROW(ends_chunk(0, 0, false), std::invalid_argument);
}

}  // namespace
}  // namespace densereward
