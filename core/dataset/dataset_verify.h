// `densereward verify`: every episode of a dataset against the checksum it carries, and the
// run's journal against the episodes present, so that corrupt and missing episodes are named.
#pragma once

#include <string>
#include <vector>

namespace densereward {

struct VerifyProblem {
  std::string where;  // "data_001.hdf5 demo_57", or a shard file
  std::string what;   // "checksum mismatch (...)", "unreadable: ...", "missing: ..."
};

struct VerifyReport {
  int shards = 0, episodes = 0, ok = 0, unchecked = 0;  // unchecked: written without a checksum
  std::vector<VerifyProblem> corrupt, missing;
};

// Throws ConfigError when `dir` holds no shard and no journal.
// Each shard is checked in a child process unless `isolate_shards` is false (the fuzz harness,
// which must see the checks run in its own process).
VerifyReport verify_dataset(const std::string& dir, bool isolate_shards = true);

}  // namespace densereward
