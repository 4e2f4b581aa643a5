// The explain workflow: what a recording of MPC's candidates (`mpc --record-groups`) shows about a
// scorer. For every group: how well the chooser's scores ordered the candidates (the Spearman
// correlation of its 28 scores with the 28 labels), in OUT/groups.csv and, per episode,
// OUT/explain.md. For the groups asked for: a scorer's score of every candidate again, and occlusion
// maps (core/evaluation/occlusion.h) of the chosen candidate, the one the scorer prefers and the one
// with the best label, as OUT/group_K.png and OUT/group_K.json.
//
// Bad input is refused before anything is written (ConfigError): a group the file lacks, --group
// without --scorer or the reverse, a scorer that reads no images, a patch larger than the frames, a
// scorer that sees other cameras or another history than the file holds. A scorer that scores none
// of a group's candidates fails the run (RunError); the groups written before it are kept.
#pragma once

#include <string>
#include <vector>

#include "core/evaluation/occlusion.h"
#include "core/workflows/context.h"

namespace densereward {

struct ExplainOptions {
  std::string groups_file, out = "explain", scorer;
  std::vector<int> groups;
  OcclusionOptions occlusion;
  int scale = 3;  // the picture's frames are drawn this many times their size
};

struct ExplainReport {
  std::string markdown;  // explain.md's text
};

// Each group's files go to `log` as they are written.
ExplainReport explain(Context& ctx, const ExplainOptions& options, const Log& log = {});

}  // namespace densereward
