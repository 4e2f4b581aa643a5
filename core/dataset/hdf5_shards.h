// Shard files made from episodes already written elsewhere: the generator writes each accepted
// episode to its own small file first (an atomic rename makes it visible whole or not at all),
// then joins them into data_NNN.hdf5 shards; `merge` joins the shards of several runs. Groups
// are copied with H5Ocopy, so compressed camera frames move without being decoded.
#pragma once

#include <string>
#include <vector>

#include "core/dataset/episode_split.h"

namespace densereward {

struct EpisodeSource {
  std::string file;   // an HDF5 file in the dataset layout
  std::string group;  // "demo_N" under /data
};

// Writes `path` (through `path`.tmp and a rename) holding the given episodes in order, with the
// shard attributes (env_args, total frames, image convention) and robomimic's masks of its demos:
// mask/train and mask/valid (the test side of `split`, by in_test_split) and mask/<failure mode>.
// Throws RunError naming the file on any failure.
void assemble_shard(const std::string& path, const std::vector<EpisodeSource>& episodes, const std::string& env_args,
                    const SplitOptions& split);

}  // namespace densereward
