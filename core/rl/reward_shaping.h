// RL reward shaping with a reward model, the two rules of the paper (its sections 4.3 and 4.4).
//
// PPO-style: the model scores action chunks of C steps; the score lands on the chunk's last step:
//   r_t = alpha * r_sim_t + beta * r_model(chunk of t)   if t ends a chunk (or the episode)
//   r_t = alpha * r_sim_t                                otherwise,        beta = C / T_max.
// DSRL-style: r_t = -1 + r_model_t, except that the final step of a successful episode gets
//   r_model alone.
#pragma once

#include <optional>
#include <vector>

namespace densereward {

struct PpoShaping {
  int chunk = 5;        // C
  int max_steps = 100;  // T_max
  double alpha = 1.0;
  // beta defaults to C / T_max; set >= 0 to override.
  double beta = -1.0;
  [[nodiscard]] double effective_beta() const { return beta >= 0 ? beta : static_cast<double>(chunk) / max_steps; }
};

// Steps at which the model is queried: the last step of every chunk, and the episode's last step.
std::vector<int> chunk_ends(int steps, int chunk);

// `model_at_chunk_ends[k]` is the model's score at chunk_ends(steps, chunk)[k].
std::vector<double> shape_ppo(const std::vector<double>& r_sim, const std::vector<double>& model_at_chunk_ends,
                              const PpoShaping& options);

std::vector<double> shape_dsrl(const std::vector<double>& r_model, bool success);

// The same rules one step at a time, for a caller that scores as it goes (the RL environment);
// the whole-episode functions above are made of these.
// Step t (from 0) ends a chunk when it is a chunk's last step or the episode's last.
bool ends_chunk(int t, int chunk, bool last_step);
// `model`: the chunk's score when the step ends a chunk, nullopt otherwise.
double ppo_step_reward(double r_sim, std::optional<double> model, const PpoShaping& options);
// `final_success`: the step is the last of a successful episode.
double dsrl_step_reward(double r_model, bool final_success);

}  // namespace densereward
