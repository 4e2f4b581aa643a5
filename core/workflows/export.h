// The export workflow: a dataset as ms-swift JSONL (core/dataset/swift_export.h) or as a LeRobot
// v3.0 dataset (tools/lerobot_export.py, run with a Python that has pyarrow, PyAV and h5py), and a
// trained model in another format through the trainer plugin that wrote it (ONNX for the `onnx`
// scorer and other runtimes).
#pragma once

#include <string>

#include "core/dataset/swift_export.h"
#include "core/workflows/context.h"

namespace densereward {

// What was written to `out` (samples, episodes, the contract beside it).
SwiftExport export_swift_dataset(const std::string& dataset, const SwiftOptions& options, const std::string& out);

struct LerobotOptions {
  std::string python = "python3";  // the interpreter that runs the tool
  std::string tool;                // tools/lerobot_export.py (installed under share/densereward/tools)
  SplitOptions split;              // side all | train | test of the dataset's seeded split
  int crf = 18;                    // H.264 quality
  bool overwrite = false;
  bool skip_damaged = false;       // leave damaged episodes out instead of refusing the dataset
};

// Runs the tool over the chosen episodes: their labels checked here, every array the tool reads
// against its checksum by the tool before it writes anything of the episode (a damaged one is
// named, and refused or with skip_damaged left out); throws ConfigError / RunError with its reason.
// Returns the damaged episodes this reader left out (the tool names its own on stderr).
std::vector<DamagedEpisode> export_lerobot_dataset(const std::string& dataset, const LerobotOptions& options,
                                                   const std::string& out);

// Throws RunError with the trainer's reason when it cannot.
void export_model(Context& ctx, const std::string& model, const std::string& format, const std::string& trainer,
                  const std::string& out);

}  // namespace densereward
