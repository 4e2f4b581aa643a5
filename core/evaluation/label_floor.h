// The label floor: an estimate of the lowest MAE an image-only model can reach on a dataset.
//
// A model that sees only its frames (the current one and its history window) cannot know what the
// frames do not show: how noisy a `smooth` episode's controller was, a collision of `recover` that
// left the window, the mode an episode was made in. Frames whose visible state is the same but
// whose labels differ set a floor under any such model's error. The floor is estimated with an
// oracle blind in the same way: for every frame, the median label (what minimises the absolute
// error) of the k frames of *other* episodes whose visible state is nearest, the visible state
// being the simulator's truth of what the window's frames show (end-effector and object position,
// gripper opening at each of the H + 1 frames picked by time) and the instruction's object and
// container. The estimate is honest in both directions only up to the data: with few episodes the
// neighbours are far and the floor reads high; it is printed beside a scorer's MAE, not used as a
// bound in any test.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

namespace densereward {

struct LabelFloorOptions {
  int history = 2;
  double stride = 0.2;  // seconds
  int neighbours = 10;  // k
};

struct LabelFloor {
  std::map<std::string, double> mae;   // per failure mode, and "all"
  std::map<std::string, long> frames;  // frames behind each
  int episodes = 0;
};

// Over the episodes of `data` with these indices (EpisodeSummary::index). Frames of an episode with no
// other episode of the same object and container fall back to every other episode. Needs at least
// two episodes (an empty result otherwise: "n/a").
LabelFloor label_floor(const DatasetReader& data, const std::vector<int>& episodes, const LabelFloorOptions& options);

}  // namespace densereward
