// Occlusion sensitivity: which parts of a scorer's input hold up its score. One square patch of one
// camera at a time is hidden (filled with each frame's mean colour, in every frame of that camera,
// history and current alike, so no earlier frame still shows what the patch hides) and the input
// scored again; the map is how much the score fell. It works for any scorer that reads images,
// through Scorer::score_batch, so a plugin needs no gradients or hooks of its own. (The occlusion
// test of Zeiler and Fergus, 2014; written here because the libraries in the build offer it only
// for their own networks, not for a scorer behind the plugin interface.)
#pragma once

#include <string>
#include <vector>

#include "densereward/scorer.h"

namespace densereward {

struct OcclusionOptions {
  int patch = 16;  // side of the hidden square (pixels of the camera's frames)
  int stride = 8;  // step between patches; the last row and column reach the far edges
  int batch = 32;  // inputs per score_batch call
};

struct OcclusionMap {
  int camera = 0;             // 0: the input's history/current; k >= 1: input.more[k - 1]
  int width = 0, height = 0;  // the camera's frame size
  int patch = 0;
  double base = 0.0;        // the input's score as it is
  std::vector<int> xs, ys;  // left and top edges of the patches
  // drop[row * xs.size() + col]: base minus the score with patch (xs[col], ys[row]) hidden; NaN
  // where that score failed. Positive: what the patch hides raised the score.
  std::vector<double> drop;
  int failed = 0;  // patches whose score failed
  std::string first_failure;

  // Per pixel (row-major, width x height): the mean drop of the scored patches covering it (NaN
  // where none was scored).
  [[nodiscard]] std::vector<double> per_pixel() const;
  // The largest drop and the patch it belongs to (index into drop); -1 when none was scored.
  [[nodiscard]] int strongest() const;
};

// How a map's strongest patches fall on a disc of its camera's frame (where it shows the object or
// the container: core/dataset/candidate_groups.h's regions): the rank by drop among the scored
// patches (1 + those that lowered the score more) of the strongest patch overlapping the disc, 0 when
// no patch on it lowered the score; how many scored patches overlap it; and their share of the map's
// positive drop (NaN when no patch lowered the score).
struct RegionShare {
  int best_rank = 0;
  int patches = 0;
  int scored = 0;  // the map's scored patches (the ranks' range)
  double positive_share = 0.0;
};
RegionShare region_share(const OcclusionMap& map, double x, double y, double radius);

// The patch corners along a side of `size` pixels: 0, stride, ... and size - patch last. Throws
// ConfigError when patch or stride is not in 1..size.
std::vector<int> patch_corners(int size, int patch, int stride);

// One map per camera of `input` (its current frame, then `more`'s). Throws RunError with the
// scorer's reason when `input` itself fails to score, ConfigError when the options do not fit the
// frames or a camera's frames differ in size.
std::vector<OcclusionMap> occlusion_maps(Scorer& scorer, const ScoreInput& input,
                                         const OcclusionOptions& options);

// A column of an explanation picture: a caption, and per camera the current frame and its map.
struct OcclusionPanel {
  std::string caption;
  std::vector<ImageView> frames;   // the current frame of each camera
  std::vector<OcclusionMap> maps;  // the same cameras' maps
};

// A PNG with a column per panel and a row per camera: the frame scaled up `scale` times with its
// map over it, red where hiding a region lowers the score and blue where it raises it, all on one
// scale (the largest |drop| of every map) so the columns compare. Throws RunError naming the file
// when it cannot be written.
void write_occlusion_picture(const std::string& path, const std::vector<OcclusionPanel>& panels,
                             const std::vector<std::string>& camera_names, int scale = 3);

}  // namespace densereward
