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
//  - A trainer may also learn from candidate groups (add_group): the candidates MPC rolled out
//    from one state, each with the frames a scorer saw and the label of the state it reached, for a
//    loss on their order (which candidate control would pick) besides the per-frame error. The
//    default refuses them; a trainer that takes them says so in its docs.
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

// Candidates rolled out from one state (one MPC decision): what a scorer saw of each and the
// dataset's label of the state each reached. The frames were picked for `history` frames
// `history_stride` seconds apart and the cameras named, which must be the trainer's own.
struct TrainingGroup {
  std::string instruction, source;
  std::vector<std::string> cameras;  // in the order of each candidate's frames
  int history = 0;
  double history_stride = kDefaultHistoryStride;
  // frames[c]: candidate c's frames, for each camera in turn its history (oldest first), then
  // its current frame: cameras.size() * (history + 1) images.
  std::vector<std::vector<ImageView>> frames;
  std::span<const float> labels;  // one per candidate
  // One per candidate: the end effector's distance to the object after it (m); empty when the
  // recording does not say. Privileged, for training only (e.g. to order candidates whose labels tie).
  std::span<const float> distances;
  bool validation = false;  // held out: measured every epoch, never trained on
};

struct TrainingProgress {
  int epoch = 0, epochs = 0;             // the epoch in progress, 1-based
  long samples = 0, samples_per_epoch = 0;  // done in this epoch
  double loss = 0;                       // mean training loss of this epoch so far
  double val_mae = -1;                   // validation MAE of the last finished epoch; -1 before
  double val_rank = -1;                  // validation groups' pairwise order accuracy; -1: none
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
  // Per epoch, over the validation groups: the share of candidate pairs (labels differing) that
  // the model orders as their labels do. Empty without validation groups.
  std::vector<double> epoch_val_rank;
  long train_samples = 0, validation_samples = 0;  // per epoch
  double seconds = 0;              // spent in this call
  double samples_per_second = 0;   // training samples per second over this call's epochs
  bool stopped = false;            // ended early by `stop`
  int best_epoch = 0;              // the epoch whose weights the model file holds
};

class RewardTrainer {
 public:
  static constexpr const char* kKind = "trainer";
  // 2: history_stride() in seconds, cameras(), states; 3: add_group(), val_rank; 4: TrainingGroup::distances
  static constexpr std::uint32_t kInterfaceVersion = 4;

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
  // A group of candidates from one state; the default refuses (this trainer learns from frames only).
  virtual Status add_group(const TrainingGroup& group) {
    (void)group;
    return Status::error("this trainer does not learn from candidate groups");
  }
  virtual Result<TrainingResult> train(const TrainingJob& job) = 0;

  virtual Status export_model(const std::string& model_path, const std::string& format, const std::string& out_path) {
    (void)model_path;
    (void)out_path;
    return Status::error("this trainer cannot export models to '" + format + "'");
  }
};

}  // namespace densereward
