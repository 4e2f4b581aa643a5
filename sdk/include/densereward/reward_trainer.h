// RewardTrainer: fits a reward model to labelled episodes and writes a model file that a scorer
// of the same plugin loads (`scorer: { plugin: learned, model: FILE }`).
//
// Contract for a plugin author:
//  - The core reads the dataset and hands every episode over once through add_episode(), frames
//    of one camera in order with one reward label each (and the frames of the other cameras the
//    trainer names in cameras(), the first of which is the one `frames` holds), the seconds between
//    frames (history by time, history.h) and the simulation's state of each frame, which a trainer
//    may use as training-only targets (the model it writes must score from images alone). The trainer copies what it keeps (at its
//    own resolution); the views are valid only during the call.
//  - Episodes marked `validation` are held out: never trained on, measured after every epoch.
//  - train() runs the epochs and writes the model of the epoch with the lowest validation MAE
//    (the last epoch's without validation episodes); it calls `progress` at least every few hundred samples and at the end of
//    each epoch, writes a checkpoint after every epoch (so a killed run loses at most one epoch)
//    and resumes from the last checkpoint in `checkpoint_dir` when `resume` is set. The same
//    episodes, parameters and seed give the same model.
//  - export_model() converts a model file this trainer wrote into another format ("onnx") for
//    scorers that run models trained elsewhere; the default says the format is not supported.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "densereward/history.h"
#include "densereward/status.h"
#include "densereward/types.h"

namespace densereward {

// Simulation truth about one frame: training-only targets (auxiliary losses), never model inputs.
struct FrameState {
  int phase = 0;                 // Phase as a number (episode.h)
  float ee_object_distance = 0;  // metres
  float object_height = 0;       // metres of the object's centre above its resting height
  float gripper_opening = 0;     // metres between the fingers
};

struct TrainingEpisode {
  std::string instruction, failure_mode, source;
  std::span<const ImageView> frames;  // one camera (cameras()[0] when the trainer names any), in order
  std::vector<std::span<const ImageView>> more_frames;  // cameras()[1], ...: the same frames' other views
  std::span<const float> rewards;     // the label of each frame
  std::span<const FrameState> states;  // one per frame (may be empty for data without them)
  double frame_dt = 0.05;             // seconds between frames
  bool validation = false;            // held out: measured every epoch, never trained on
};

struct TrainingProgress {
  int epoch = 0, epochs = 0;             // the epoch in progress, 1-based
  long samples = 0, samples_per_epoch = 0;  // done in this epoch
  double loss = 0;                       // mean training loss of this epoch so far
  double val_mae = -1;                   // validation MAE of the last finished epoch; -1 before
  double samples_per_second = 0;         // training throughput of this epoch
  bool epoch_done = false;
};

struct TrainingJob {
  std::string model_path;      // the model file written at the end
  std::string checkpoint_dir;  // one checkpoint per epoch goes here
  bool resume = false;         // continue from the last checkpoint in checkpoint_dir
  std::function<void(const TrainingProgress&)> progress;
  // Set (e.g. by SIGINT): stop after the current batch; the last finished epoch's checkpoint
  // stays for a resume, and no model file is written.
  const std::atomic<bool>* stop = nullptr;
};

struct TrainingResult {
  int epochs_done = 0;
  int resumed_at_epoch = 0;        // epochs found in the checkpoint (0: a fresh start)
  std::vector<double> epoch_loss;  // mean training loss per epoch (resumed epochs included)
  std::vector<double> epoch_val_mae;
  long train_samples = 0, validation_samples = 0;  // per epoch
  double seconds = 0;              // spent in this call
  double samples_per_second = 0;   // training samples per second over this call's epochs
  bool stopped = false;            // ended early by `stop`
  int best_epoch = 0;              // the epoch whose weights the model file holds
};

class RewardTrainer {
 public:
  static constexpr const char* kKind = "trainer";
  static constexpr std::uint32_t kInterfaceVersion = 2;  // 2: history_stride() in seconds, cameras(), states

  RewardTrainer() = default;
  RewardTrainer(const RewardTrainer&) = delete;
  RewardTrainer& operator=(const RewardTrainer&) = delete;
  virtual ~RewardTrainer() = default;

  // History frames before the current one in every sample, history_stride() seconds apart.
  [[nodiscard]] virtual int history_length() const = 0;
  [[nodiscard]] virtual double history_stride() const { return kDefaultHistoryStride; }
  // The cameras the model sees (empty: the one the caller chooses).
  [[nodiscard]] virtual std::vector<std::string> cameras() const { return {}; }

  virtual Status add_episode(const TrainingEpisode& episode) = 0;
  virtual Result<TrainingResult> train(const TrainingJob& job) = 0;

  virtual Status export_model(const std::string& model_path, const std::string& format, const std::string& out_path) {
    (void)model_path;
    (void)out_path;
    return Status::error("this trainer cannot export models to '" + format + "'");
  }
};

}  // namespace densereward
