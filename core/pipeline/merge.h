// `densereward merge`: joins the shards of one sharded run (`generate --shard K/N`, run by hand,
// by mpirun or as a Slurm job array) into one dataset, exactly the one the unsharded run makes:
// the same episode indices, seeds, labels and frames, in shards of the same size, with one
// statistics table. It refuses shards of different configs or settings, shards that are not
// complete, a missing or doubled shard, and any seed or episode index that appears twice.
#pragma once

#include <string>
#include <vector>

#include "core/pipeline/generator.h"

namespace densereward {

struct MergeSummary {
  int shards = 0, episodes = 0;
  GenerationStats stats;
};

// `inputs`: shard run directories, or directories holding shard-K-of-N subdirectories.
MergeSummary merge_shards(const std::vector<std::string>& inputs, const std::string& out, bool overwrite);

}  // namespace densereward
