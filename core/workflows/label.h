// The label workflow (`densereward label DEMOS.hdf5 --out DIR`): demonstrations recorded by others
// in robosuite's HDF5 layout (core/demos/robosuite_demos.h) labelled as the product labels its own
// episodes (core/demos/demo_labeller.h) and written as a dataset every other command reads
// (DIR/data_000.hdf5), with DIR/label_report.md and .json: per demo, what was labelled (frames,
// events, the task outcomes, what its model needed for MuJoCo 2.2) or why it could not be; and
// DIR/stats.json (episodes, frames, renders, wall_seconds, as generate's).
//
// With branch modes, each labelled demo is also branched at one of its frames into simulated
// failure episodes of its scene (core/demos/demo_branch.h), one per mode when one of
// `branch_tries` seeds is accepted, written after it with the attributes branch_of (the demo's
// group in the dataset) and branch_frame; the report gives every mode's attempts, acceptances and
// rejection reasons. The modes are the config's modes: entries, run on its physics: and planner:.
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
  std::vector<std::string> branch_modes;  // failure modes (the config's modes: names) to branch into
  int branch_frame = -1;                  // the frame to branch at; -1: half-way to the first touch
  int branch_tries = 3;                   // seeds tried per demo and mode
};

struct LabelSummary {
  int labelled = 0, failed = 0, succeeded = 0;  // succeeded: by the tracker's outcome
  int branch_attempts = 0, branches = 0;        // branches: accepted and written
  long frames = 0, images = 0;
  std::string report;  // the Markdown report's path
};

LabelSummary label_demonstrations(Context& ctx, const LabelRequest& request, const Log& log);

}  // namespace densereward
