#include "core/rl/reward_shaping.h"

#include <stdexcept>
#include <string>

namespace densereward {

std::vector<int> chunk_ends(int steps, int chunk) {
  if (chunk < 1) throw std::invalid_argument("chunk must be at least 1");
  std::vector<int> out;
  for (int t = chunk - 1; t < steps; t += chunk) out.push_back(t);
  if (steps > 0 && (out.empty() || out.back() != steps - 1)) out.push_back(steps - 1);
  return out;
}

std::vector<double> shape_ppo(const std::vector<double>& r_sim, const std::vector<double>& model, const PpoShaping& o) {
  const std::vector<int> ends = chunk_ends(static_cast<int>(r_sim.size()), o.chunk);
  if (model.size() != ends.size())
    throw std::invalid_argument("need " + std::to_string(ends.size()) + " chunk scores, got " + std::to_string(model.size()));
  std::vector<double> out(r_sim.size());
  for (size_t t = 0; t < r_sim.size(); ++t) out[t] = o.alpha * r_sim[t];
  const double beta = o.effective_beta();
  for (size_t k = 0; k < ends.size(); ++k) out[static_cast<size_t>(ends[k])] += beta * model[k];
  return out;
}

std::vector<double> shape_dsrl(const std::vector<double>& r_model, bool success) {
  std::vector<double> out(r_model.size());
  for (size_t t = 0; t < r_model.size(); ++t) out[t] = -1.0 + r_model[t];
  if (success && !out.empty()) out.back() = r_model.back();
  return out;
}

}  // namespace densereward
