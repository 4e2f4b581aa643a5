// Exports a dataset for VLM fine-tuning with ms-swift (its custom-dataset JSONL):
//   {"messages": [{"role": "system", "content": PROMPT},
//                 {"role": "user", "content": "<image>...<image>Task: INSTRUCTION ..."},
//                 {"role": "assistant", "content": "0.374"}],
//    "images": ["/abs/path/demo_3/exterior_000010.jpg", ...]}
// one sample per labelled frame (every `every`-th), history frames first and the current frame
// last, one <image> per listed image; frames are written once as JPEG beside the JSONL. The turn
// layout, prompt, encoding and history are the reward-model contract (densereward/
// vlm_contract.h), written as <name>.contract.json beside the JSONL for the scorer that will
// query the fine-tuned model. `split` takes the train or test side of the dataset's seeded split
// (split.json, as `train` and `eval` use it), so no episode has frames on both sides.
#pragma once

#include <string>

#include "core/dataset/episode_split.h"
#include "core/dataset/hdf5_reader.h"
#include "densereward/history.h"
#include "densereward/vlm_contract.h"

namespace densereward {

struct SwiftOptions {
  int history = 2;   // 0..3 history frames
  double stride = 0.2;  // seconds between history frames (history by time, densereward/history.h)
  int every = 1;     // one sample every this many frames
  std::string camera = "exterior";
  std::string prompt_file;  // the system prompt (configs/prompts/reward_prompt.txt)
  SplitOptions split;       // side all | train | test
  bool skip_damaged = false;  // (export_swift_dataset) leave damaged episodes out instead of refusing
};

struct SwiftExport {
  long samples = 0;
  int episodes = 0;
  std::string contract_path;  // <name>.contract.json beside the JSONL
  std::vector<DamagedEpisode> skipped;  // damaged episodes left out (a reader that skips them)
};

// The contract path of a JSONL file: train.jsonl -> train.contract.json.
std::string contract_path_of(const std::string& jsonl_path);

// Throws ConfigError / RunError naming the file; on failure nothing of the export is left (no
// JSONL, no .tmp, no images folder it made).
SwiftExport export_swift(const DatasetReader& data, const SwiftOptions& options, const std::string& jsonl_path);

}  // namespace densereward
