// The train/test split of a dataset: a seeded draw per episode index (the rule below), whose seed
// and test fraction are fixed in split.json in the dataset directory the first time the split is
// asked for (later calls use the file's, whatever they pass), so that `train` never sees the
// episodes `eval --split test` scores. Used by training and evaluation, and by the shard writer
// for the robomimic masks (mask/train, mask/valid) it stores in every shard.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

namespace densereward {

struct SplitOptions {
  std::string side = "all";   // all | train | test
  std::uint64_t seed = 0;     // the split's seed (used when split.json is first written)
  double test_fraction = 0.2;
};

// The rule: whether episode `index` is on the test side of the split of this seed and fraction.
// It depends on nothing else, so an episode keeps its side as a run grows or is merged.
bool in_test_split(std::uint64_t seed, double test_fraction, int index);
// The index the rule is applied to for an episode: its own, or, for a branch of another episode of
// the dataset (the "branch_of" attribute names its group, "demo_N"), N: a branch shares its parent's
// scene, so it falls on its parent's side and train and test never share a scene.
int split_index(int index, const std::string& branch_of);

// The seed and fraction of the split of dataset directory `dir`: split.json's when it exists, else
// the given ones. Throws ConfigError naming a damaged split.json.
SplitOptions dataset_split(const std::string& dir, SplitOptions defaults = {});

// The indices of the episodes on the chosen side, in dataset order; writes split.json when the
// dataset has none. Throws ConfigError for an unknown side or a damaged split.json (naming the
// file).
std::vector<int> split_indices(const DatasetReader& data, const SplitOptions& options);

}  // namespace densereward
