// The label workflow (`densereward label DEMOS.hdf5 --out DIR`): demonstrations recorded by others
// in robosuite's HDF5 layout (core/demos/robosuite_demos.h) labelled as the product labels its own
// episodes (core/demos/demo_labeller.h) and written as a dataset every other command reads
// (DIR/data_000.hdf5), with DIR/label_report.md and .json: per demo, what was labelled (frames,
// events, the task outcomes, what its model needed for MuJoCo 2.2) or why it could not be; and
// DIR/stats.json (episodes, frames, renders, wall_seconds, as generate's).
//
// A demo that cannot be labelled is reported and left out; when none can, the run fails (RunError)
// and writes no dataset. A DIR that already holds a dataset is refused unless overwriting, so that
// nothing already written is lost.
#pragma once

#include <string>
#include <vector>

#include "core/workflows/context.h"

namespace densereward {

struct LabelRequest {
  std::string demos;                // the demonstration file
  std::string out;                  // the dataset directory
  std::string config;               // cameras, renderer, episode thresholds (default: configs/label_robosuite.yaml)
  std::vector<std::string> assets;  // robosuite's models/assets folders, where recorded paths are not found
  // The task's bodies in the demo's model; empty: robosuite's names for the file's env.
  std::string object, container, table, robot_root, ee_link;
  bool no_images = false;
  bool overwrite = false;
};

struct LabelSummary {
  int labelled = 0, failed = 0, succeeded = 0;  // succeeded: by the tracker's outcome
  long frames = 0, images = 0;
  std::string report;  // the Markdown report's path
};

LabelSummary label_demonstrations(Context& ctx, const LabelRequest& request, const Log& log);

}  // namespace densereward
