// The shape workflow (`densereward shape`): a dataset's episodes scored by a scorer and the scores
// turned into RL rewards by one of the shaping rules of core/rl/reward_shaping.h, one CSV row per
// frame (episode, failure_mode, step, r_sim, r_model, r_shaped). r_sim is the simulator's sparse
// reward (1 on the last step of a success episode); r_model the scorer's score (0 where it scored
// nothing).
//
// An unknown rule, scorer or camera is a ConfigError; an output that cannot be written a RunError.
#pragma once

#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

#include "core/workflows/context.h"

namespace densereward {

struct ShapeOptions {
  std::string rule = "ppo";  // ppo: alpha r_sim + beta r_model at chunk ends; dsrl: -1 + r_model
  std::string camera = "exterior";
  std::string out;    // the CSV file
  int chunk = 5;      // ppo's action chunk C
  int max_steps = 100;  // ppo's T_max (beta = C / T_max)
  bool skip_damaged = false;  // leave damaged episodes out (listed in `skipped`) instead of refusing
  std::vector<DamagedEpisode>* skipped = nullptr;  // where to list them (may be null)
};

// Returns the number of rows written; the CSV is written whole or not at all.
long shape_rewards(Context& ctx, const std::string& dataset, const std::string& scorer, const ShapeOptions& options);

}  // namespace densereward
