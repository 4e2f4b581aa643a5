// The train/test split of a dataset: a fixed, seeded assignment by episode index, written to
// split.json in the dataset directory the first time it is asked for (later calls read it back),
// so that `train` never sees the episodes `eval --split test` scores. Used by training and by
// evaluation alike.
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

// The indices of the episodes on the chosen side, in dataset order. Throws ConfigError for an
// unknown side or a damaged split.json (naming the file).
std::vector<int> split_indices(const DatasetReader& data, const SplitOptions& options);

}  // namespace densereward
