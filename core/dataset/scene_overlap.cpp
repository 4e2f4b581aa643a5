#include "core/dataset/scene_overlap.h"

#include <set>
#include <unordered_map>

#include "core/common/errors.h"

namespace densereward {

SceneSet scene_set(const DatasetReader& data, const std::string& role, const std::vector<int>* indices) {
  SceneSet s;
  s.name = data.dir() + " (" + role + ")";
  std::set<int> keep;
  if (indices != nullptr) keep.insert(indices->begin(), indices->end());
  for (const EpisodeSummary& e : data.episodes())
    if (indices == nullptr || keep.count(e.index)) {
      s.seeds.push_back(e.seed);
      s.episodes.push_back(e.group);
    }
  return s;
}

void refuse_shared_scenes(const SceneSet& train, const SceneSet& test) {
  std::unordered_map<std::uint64_t, size_t> first;
  for (size_t i = 0; i < train.seeds.size(); ++i) first.emplace(train.seeds[i], i);
  size_t shared = 0, example_test = 0, example_train = 0;
  for (size_t j = 0; j < test.seeds.size(); ++j)
    if (auto it = first.find(test.seeds[j]); it != first.end()) {
      if (shared++ == 0) {
        example_test = j;
        example_train = it->second;
      }
    }
  if (shared == 0) return;
  auto where = [](const SceneSet& s, size_t i) {
    return i < s.episodes.size() ? " (" + s.episodes[i] + " there)" : std::string();
  };
  throw ConfigError(test.name + " shares " + std::to_string(shared) + " scene" + (shared > 1 ? "s" : "") + " with " +
                    train.name + ": seed " + std::to_string(test.seeds[example_test]) + " is in both" +
                    where(test, example_test) + where(train, example_train) +
                    "; a test set must share no scene with the training set (generate it with another --seed)");
}

}  // namespace densereward
