// The kNN reference: what a nearest-neighbour predictor that sees only the measured progress and
// phase of a frame's window scores on a dataset, printed beside a model's MAE as a yardstick.
//
// A model that sees only its frames (the current one and its history window) cannot know what the
// frames do not show: how noisy a `smooth` episode's controller was, a collision of `recover` that
// left the window, which mode an episode was made in before its failure shows (a collision
// episode's label rises on the mountain curve where a success's follows its progress). The
// reference predicts every frame as the median label (what minimises the absolute error) of the k
// frames of *other* episodes whose window is nearest, the window described by the measured
// progress (a function of the visible state: distances, heights, the gripper, contacts) and the
// phase of each of the H + 1 frames picked by time, among episodes of the same object and
// container where there are any.
//
// It is a reference, not a bound, and it errs both ways: the frames show more than progress and
// phase (the jitter of `smooth`, the arm heading into the table before a collision), so a model
// can beat it; and it sees the privileged progress exactly where a model must read it from pixels,
// so a model can fall short of it. With few episodes the neighbours are far. Never used as a bound
// in a test. (A true lower bound, the spread of the labels of frames whose windows look the same,
// needs windows that repeat exactly; generated episodes each have a scene of their own, so they
// do not, and the bound would be 0.)
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

namespace densereward {

struct KnnReferenceOptions {
  int history = 2;
  double stride = 0.2;  // seconds
  int neighbours = 10;  // k
};

struct KnnReference {
  std::map<std::string, double> mae;   // per failure mode, and "all"
  std::map<std::string, long> frames;  // frames behind each
  int episodes = 0;
};

// Over the episodes of `data` with these indices (EpisodeSummary::index). Frames of an episode with no
// other episode of the same object and container fall back to every other episode. Needs at least
// two episodes (an empty result otherwise: "n/a").
KnnReference knn_reference(const DatasetReader& data, const std::vector<int>& episodes, const KnnReferenceOptions& options);

}  // namespace densereward
