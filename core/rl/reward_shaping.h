// RL reward shaping with a reward model, the two rules of the paper (its sections 4.3 and 4.4).
//
// PPO-style: the model scores action chunks of C steps; the score lands on the chunk's last step:
//   r_t = alpha * r_sim_t + beta * r_model(chunk of t)   if t ends a chunk (or the episode)
//   r_t = alpha * r_sim_t                                otherwise,        beta = C / T_max.
// DSRL-style: r_t = -1 + r_model_t, except that the final step of a successful episode gets
//   r_model alone.
// Potential-based (Ng, Harada and Russell 1999), the recommended dense form:
//   r_t = r_sim_t + lambda * (gamma * Phi(s_{t+1}) - Phi(s_t)),  Phi = the model's score,
// with Phi = 0 after a terminal step (the episode ended on success): the shaping terms of an
// episode telescope to lambda * (gamma^T Phi_T - Phi_0) discounted, whatever happened between, so
// the optimal policies of the sparse task are kept, and succeeding (sparse 1, Phi_T = 0) is worth
// at least as much as hovering short of it for the rest of the episode (Phi <= 1, lambda <= 1).
// The rules preserve the task's optimum as follows: potential-based yes; dense (the score every
// step) no (lingering pays); PPO's rule no when terminating on success (each chunk's score is paid
// again); DSRL's yes for scores in [0, 1] (every step costs, so finishing sooner pays).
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

struct PotentialShaping {
  double lambda = 1.0;  // weight of the shaping term, in [0, 1]
  double gamma = 0.99;  // the learner's discount, in [0, 1]
};
// `phi`, `phi_next`: the model's score before and after the step; `terminal`: the step ended the
// episode on success (Phi of what follows is 0). A truncated episode is not terminal.
double potential_step_reward(double r_sim, double phi, double phi_next, bool terminal, const PotentialShaping& options);
// A whole episode: `phi` has one value per state, r_sim.size() + 1 of them.
std::vector<double> shape_potential(const std::vector<double>& r_sim, const std::vector<double>& phi, bool terminated,
                                    const PotentialShaping& options);

}  // namespace densereward
