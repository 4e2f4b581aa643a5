#include "core/pipeline/slot_plan.h"

#include <algorithm>
#include <utility>

#include "core/common/errors.h"

namespace densereward {

std::vector<int> mode_targets(const ModeMix& mix, int total, int per_mode, const std::vector<std::string>& only) {
  std::vector<double> weights = mix.weights;
  for (const std::string& m : only)
    if (std::find(mix.names.begin(), mix.names.end(), m) == mix.names.end()) {
      std::string names;
      for (const auto& n : mix.names) names += (names.empty() ? "" : ", ") + n;
      throw ConfigError("--modes: '" + m + "' is not a mode of " + mix.config + " (its modes: " + names + ")");
    }
  if (!only.empty())
    for (size_t i = 0; i < weights.size(); ++i)
      if (std::find(only.begin(), only.end(), mix.names[i]) == only.end()) weights[i] = 0;
  std::vector<int> out(weights.size(), 0);
  if (per_mode > 0) {
    for (size_t i = 0; i < weights.size(); ++i) out[i] = weights[i] > 0 ? per_mode : 0;
    return out;
  }
  double sum = 0;
  for (double w : weights) sum += w;
  std::vector<std::pair<double, size_t>> remainders;
  int given = 0;
  for (size_t i = 0; i < weights.size(); ++i) {
    const double share = total * weights[i] / sum;
    out[i] = static_cast<int>(share);
    given += out[i];
    remainders.push_back({-(share - out[i]), i});
  }
  std::stable_sort(remainders.begin(), remainders.end());
  for (size_t k = 0; given < total; ++k, ++given) ++out[remainders[k % remainders.size()].second];
  return out;
}

std::vector<int> interleave_modes(const std::vector<int>& target) {
  std::vector<int> out, given(target.size(), 0);
  int total = 0;
  for (int t : target) total += t;
  for (int s = 0; s < total; ++s) {
    size_t best = target.size();
    double key = 1e300;
    for (size_t i = 0; i < target.size(); ++i) {
      if (given[i] >= target[i]) continue;
      const double k = (given[i] + 1.0) / target[i];
      if (k < key) {
        key = k;
        best = i;
      }
    }
    ++given[best];
    out.push_back(static_cast<int>(best));
  }
  return out;
}

SlotPlan make_slot_plan(const std::vector<int>& targets, std::uint64_t seed, int shard_index, int shard_count) {
  SlotPlan p;
  p.seed = seed;
  p.mode_of = interleave_modes(targets);
  for (int s = 0; s < static_cast<int>(p.mode_of.size()); ++s)
    if (s % shard_count == shard_index) p.slots.push_back(s);
  return p;
}

}  // namespace densereward
