#include "core/rl/reward_shaping.h"

#include <stdexcept>
#include <string>

namespace densereward {

bool ends_chunk(int t, int chunk, bool last_step) {
  if (chunk < 1) throw std::invalid_argument("chunk must be at least 1");
  return last_step || (t + 1) % chunk == 0;
}

std::vector<int> chunk_ends(int steps, int chunk) {
  if (chunk < 1) throw std::invalid_argument("chunk must be at least 1");
  std::vector<int> out;
  for (int t = 0; t < steps; ++t)
    if (ends_chunk(t, chunk, t == steps - 1)) out.push_back(t);
  return out;
}

double ppo_step_reward(double r_sim, std::optional<double> model, const PpoShaping& o) {
  return o.alpha * r_sim + (model ? o.effective_beta() * *model : 0.0);
}

double dsrl_step_reward(double r_model, bool final_success) { return final_success ? r_model : -1.0 + r_model; }

std::vector<double> shape_ppo(const std::vector<double>& r_sim, const std::vector<double>& model, const PpoShaping& o) {
  const std::vector<int> ends = chunk_ends(static_cast<int>(r_sim.size()), o.chunk);
  if (model.size() != ends.size())
    throw std::invalid_argument("need " + std::to_string(ends.size()) + " chunk scores, got " + std::to_string(model.size()));
  std::vector<double> out(r_sim.size());
  size_t k = 0;
  for (size_t t = 0; t < r_sim.size(); ++t) {
    std::optional<double> m;
    if (k < ends.size() && ends[k] == static_cast<int>(t)) m = model[k++];
    out[t] = ppo_step_reward(r_sim[t], m, o);
  }
  return out;
}

std::vector<double> shape_dsrl(const std::vector<double>& r_model, bool success) {
  std::vector<double> out(r_model.size());
  for (size_t t = 0; t < r_model.size(); ++t) out[t] = dsrl_step_reward(r_model[t], success && t + 1 == r_model.size());
  return out;
}

double potential_step_reward(double r_sim, double phi, double phi_next, bool terminal, const PotentialShaping& o) {
  return r_sim + o.lambda * (o.gamma * (terminal ? 0.0 : phi_next) - phi);
}

std::vector<double> shape_potential(const std::vector<double>& r_sim, const std::vector<double>& phi, bool terminated,
                                    const PotentialShaping& o) {
  if (phi.size() != r_sim.size() + 1)
    throw std::invalid_argument("need " + std::to_string(r_sim.size() + 1) + " potentials (one per state), got " +
                                std::to_string(phi.size()));
  std::vector<double> out(r_sim.size());
  for (size_t t = 0; t < r_sim.size(); ++t)
    out[t] = potential_step_reward(r_sim[t], phi[t], phi[t + 1], terminated && t + 1 == r_sim.size(), o);
  return out;
}

}  // namespace densereward
