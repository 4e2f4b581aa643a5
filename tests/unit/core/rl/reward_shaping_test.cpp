// The paper's two shaping rules and the potential-based one on worked examples.
#include "core/rl/reward_shaping.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

// The shaping terms of any episode telescope: their discounted sum is lambda * (gamma^T Phi_T -
// Phi_0), with Phi_T = 0 when the episode ended on success, whatever the potentials between.
TEST(PotentialShaping, DiscountedShapingTelescopes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PotentialShaping o;
  o.lambda = 0.7;
  o.gamma = 0.97;
  for (const bool terminated : {false, true}) {
    const size_t steps = 40;
    std::vector<double> phi(steps + 1), r_sim(steps, 0.0);
    for (double& p : phi) p = u(rng);
    const std::vector<double> r = shape_potential(r_sim, phi, terminated, o);
    double discounted = 0;
    for (size_t t = 0; t < steps; ++t) discounted += std::pow(o.gamma, static_cast<double>(t)) * r[t];
    const double last = terminated ? 0.0 : phi[steps];
    EXPECT_NEAR(discounted, o.lambda * (std::pow(o.gamma, static_cast<double>(steps)) * last - phi[0]), 1e-12) << terminated;
  }
  EXPECT_THROW(shape_potential({0, 0}, {0.1, 0.2}, false, o), std::invalid_argument);
}

// Succeeding at step k is worth more than hovering at any potential short of success until T.
TEST(PotentialShaping, SucceedingBeatsHovering) {
  PotentialShaping o;  // lambda 1, gamma 0.99
  const size_t T = 100;
  auto ret = [&](const std::vector<double>& r) {
    double g = 0;
    for (size_t t = 0; t < r.size(); ++t) g += std::pow(o.gamma, static_cast<double>(t)) * r[t];
    return g;
  };
  std::vector<double> rise(31), hover(T + 1, 0.99);
  for (size_t t = 0; t < rise.size(); ++t) rise[t] = 0.1 + 0.03 * static_cast<double>(t);  // to 1.0 at the success
  for (size_t t = 0; t < 31; ++t) hover[t] = rise[t];
  std::vector<double> succeed_sim(30, 0.0), hover_sim(T, 0.0);
  succeed_sim.back() = 1.0;
  const double succeed = ret(shape_potential(succeed_sim, rise, true, o));
  const double hovering = ret(shape_potential(hover_sim, hover, false, o));
  EXPECT_GT(succeed, hovering);
  // The dense score every step prefers hovering: why `config check` warns about it.
  double dense_succeed = 0, dense_hover = 0;
  for (size_t t = 0; t < 30; ++t) dense_succeed += std::pow(o.gamma, static_cast<double>(t)) * rise[t + 1];
  for (size_t t = 0; t < T; ++t) dense_hover += std::pow(o.gamma, static_cast<double>(t)) * hover[t + 1];
  EXPECT_GT(dense_hover, dense_succeed);
}

}  // namespace
}  // namespace densereward
