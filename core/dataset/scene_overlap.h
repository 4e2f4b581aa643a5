// Scene hygiene between a training set and a test set: an episode's scene (layout, objects,
// instruction, plan seeds) is a function of its seed, so two episodes with one seed replay one
// scene, whatever their modes. A model tested on scenes it was trained on reports an optimistic
// error; `train`, `eval` and `ablate` refuse such a pair up front.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

namespace densereward {

// One side of the comparison: a name for messages ("out/data/train (training set)") and the
// episode seeds, with the episode each belongs to ("demo_12") where it is known.
struct SceneSet {
  std::string name;
  std::vector<std::uint64_t> seeds;
  std::vector<std::string> episodes;  // parallel to seeds; may be empty
};

// The episodes of `data` at `indices` (all when `indices` is null) as a scene set.
SceneSet scene_set(const DatasetReader& data, const std::string& role, const std::vector<int>* indices = nullptr);

// Throws ConfigError naming both sets, how many seeds they share and one of them (with its
// episodes) when `train` and `test` share a seed.
void refuse_shared_scenes(const SceneSet& train, const SceneSet& test);

}  // namespace densereward
