// Hands a dataset's episodes to a reward-model trainer: the episodes of the chosen split (the
// same split.json `eval` uses, so a model is never trained on the frames it is tested on) and
// modes, with a seeded, per-mode share held out for validation.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"
#include "core/dataset/scene_overlap.h"
#include "densereward/reward_trainer.h"

namespace densereward {

struct TrainingSelection {
  std::string camera = "exterior";
  std::vector<std::string> modes;  // only these failure modes (empty: all)
  std::string split = "train";     // "train": the train side of split.json; "all": every episode
  std::uint64_t split_seed = 0;
  double test_fraction = 0.2;
  int episodes_per_mode = 0;  // at most this many episodes of each mode, a seeded draw (0: all)
  double validation_fraction = 0.1;  // of the episodes, from every mode in turn (at least one from 5 on)
  std::vector<std::string> groups;   // candidate-group files trained on besides (feed_groups)
};

struct TrainingDataSummary {
  int train_episodes = 0, validation_episodes = 0;
  long train_frames = 0, validation_frames = 0;
  int train_groups = 0, validation_groups = 0;  // candidate groups (feed_groups)
  std::map<std::string, int> episodes_per_mode;  // trained on
  std::vector<std::uint64_t> seeds;              // of every episode and group fed (training and validation)
};

// The simulation's state of every frame of an episode (the trainer's training-only targets).
std::vector<FrameState> frame_states(const EpisodeSummary& episode);

// Throws ConfigError naming the dataset when a mode asked for has no episode there (or none on the
// train side), the camera is missing, or (with split "train") an episode fed shares its scene seed
// with one on the test side; RunError when the trainer refuses an episode.
// `loaded(k, n)` is called after each of the n episodes is handed over.
TrainingDataSummary feed_trainer(const DatasetReader& data, RewardTrainer& trainer, const TrainingSelection& selection,
                                 const std::function<void(int, int)>& loaded = {});

// Hands the candidate groups of each file (candidate_groups.h) to the trainer, adding to
// `summary`: a seeded share of the MPC episodes (all the groups of an episode together) is held out
// for validation. Throws ConfigError naming the file when it is not a group file or the trainer
// sees other frames than it holds, or when a group's scene is one of `test` (may be null);
// RunError when the trainer refuses a group.
void feed_groups(const std::vector<std::string>& files, RewardTrainer& trainer, std::uint64_t split_seed,
                 double validation_fraction, const SceneSet* test, TrainingDataSummary& summary);

}  // namespace densereward
