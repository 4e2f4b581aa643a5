// Exports a dataset for VLM fine-tuning with ms-swift (its custom-dataset JSONL):
//   {"messages": [{"role": "system", "content": PROMPT},
//                 {"role": "user", "content": "<image>...<image>Task: INSTRUCTION ..."},
//                 {"role": "assistant", "content": "0.374"}],
//    "images": ["/abs/path/demo_3/exterior_000010.jpg", ...]}
// one sample per labelled frame (every `every`-th), history frames first and the current frame
// last, one <image> per listed image; frames are written once as JPEG beside the JSONL.
#pragma once

#include <string>

#include "core/dataset/hdf5_reader.h"
#include "densereward/history.h"

namespace densereward {

struct SwiftOptions {
  int history = 2;   // 0..3 history frames
  double stride = 0.2;  // seconds between history frames (history by time, densereward/history.h)
  int every = 1;     // one sample every this many frames
  std::string camera = "exterior";
  std::string prompt_file;  // the system prompt (configs/prompts/reward_prompt.txt)
};

// Returns the number of samples written; throws ConfigError / RunError naming the file.
long export_swift(const DatasetReader& data, const SwiftOptions& options, const std::string& jsonl_path);

}  // namespace densereward
