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
VerifyReport verify_dataset(const std::string& dir);

}  // namespace densereward
