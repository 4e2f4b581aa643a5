// The label floor: an estimate of the lowest MAE an image-only model can reach on a dataset.
//
// A model that sees only its frames (the current one and its history window) cannot know what the
// frames do not show: how noisy a `smooth` episode's controller was, a collision of `recover` that
// left the window, which mode an episode was made in before its failure shows (a collision
// episode's label rises on the mountain curve where a success's follows its progress). Frames that
// show the same but carry different labels set a floor under any such model's error. It is
// estimated with an oracle blind in the same way: for every frame, the median label (what
// minimises the absolute error) of the k frames of *other* episodes whose window is nearest, the
// window described by what its frames show: the measured progress (a function of the visible
// state: distances, heights, the gripper, contacts) and the phase of each of the H + 1 frames
// picked by time, among episodes of the same object and container where there are any.
//
// It is an estimate, not a bound, and it errs high: the frames show more than progress and phase
// (the jitter of `smooth`, the arm heading into the table before a collision), so a model can beat
// it, and with few episodes the neighbours are far. Printed beside a scorer's MAE as a yardstick
// (a model far above it has room to improve), never used as a bound in a test.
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
