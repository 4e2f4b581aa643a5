// The `mpc:` section: model-predictive control with a scorer (the paper's section 4.2). The
// struct's initialisers are the section's defaults; its table (core/common/option_table.h)
// declares the keys from them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/common/option_table.h"
#include "densereward/params.h"

namespace densereward {

struct MpcOptions {
  int episodes = 10;                                  // per task
  int steps = 15;                                     // decision steps per episode
  double d = 0.05;                                    // candidate translation per axis (m)
  std::vector<std::string> tasks{"can", "cup", "lemon"};
  std::string container = "plate";
  double action_time = 0.4;                           // seconds each candidate runs
  std::string camera = "exterior";
  int workers = 0;                                    // rollout lanes (0: one per core, at most 28)
  std::uint64_t seed = 1;                             // run seed (episode k: a seed hashed from (seed, k))
  // What `mpc --record-groups` keeps of each candidate (candidate_groups.h): the frames a scorer
  // of these cameras, input size and history would see (a scorer in the run must see the same).
  std::vector<std::string> record_cameras{"exterior", "wrist"};
  int record_size = 96;
  int record_history = 2;
  double record_stride = 0.2;                         // seconds
};

// The section's table: its keys (types, defaults from MpcOptions{}, ranges, docs), reader and JSON.
const OptionTable<MpcOptions>& mpc_table();
ParamList mpc_params();
// Reads a checked `mpc:` section.
MpcOptions mpc_options(const Params& section);

}  // namespace densereward
