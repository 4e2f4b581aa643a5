// The `learned_trainer` trainer: fits RewardNet (reward_net.h) to labelled episodes on the CPU with
// AdamW on the squared error, one sample per labelled frame (its history picked by time,
// densereward/history.h), with random shifts and brightness changes of the frames and dropout
// against over-fitting. Architecture v2 adds training-only auxiliary targets from the simulation's
// state (phase: cross-entropy; distance to the object, object height, gripper opening: squared
// error, scaled to about [0, 1]) weighted by aux_weight, and a learning rate that warms up over the
// first share of the steps and then decays as a cosine (schedule: cosine). Given candidate groups
// (add_group: MPC's candidates from one state), every optimiser step also takes group_batch of
// them, group_candidates candidates each (a seeded draw; the same shift and brightness for all of a
// group, as one camera sees them all), with the squared error on their labels and the pairwise
// ranking loss (reward_net.h) weighted by rank_weight; validation groups are measured by the share
// of candidate pairs put in their labels' order; a frame all of a group's candidates share is kept
// once (group_frames.h). It writes the model file
// the `learned` scorer loads: the epoch with the lowest validation MAE. Deterministic for a seed and thread count: the network's initial weights come from
// torch's seeded generator, and each epoch's sample order, augmentation and dropout masks from
// generators seeded by the epoch, so a resumed run continues exactly where the killed one stood.
// With `init`, training starts from a model file's weights (fine-tuning, e.g. a DAgger round on
// the previous round's model) instead of the seeded initial ones.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/reward_trainer.h"
#include "group_frames.h"
#include "reward_inputs.h"

namespace densereward::learned {

class LearnedTrainer final : public RewardTrainer {
 public:
  using Interface = RewardTrainer;
  static constexpr const char* kName = "learned_trainer";
  static constexpr const char* kDoc = "trains the learned visual reward model (libtorch, CPU)";
  static ParamList declare_params();
  explicit LearnedTrainer(const Params& p);
  ~LearnedTrainer() override;

  [[nodiscard]] int history_length() const override { return spec_.history; }
  [[nodiscard]] double history_stride() const override { return spec_.stride; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return spec_.cameras; }
  Status add_episode(const TrainingEpisode& episode) override;
  Status add_group(const TrainingGroup& group) override;
  Result<TrainingResult> train(const TrainingJob& job) override;
  Status export_model(const std::string& model_path, const std::string& format, const std::string& out_path) override;

 private:
  struct Episode {
    std::vector<std::uint8_t> pixels;  // views x frames x S x S x 3
    std::vector<float> rewards, text;
    std::vector<FrameState> states;    // one per frame, or none
    std::vector<double> times;         // of each frame, seconds
    int frames = 0;
    bool validation = false;
  };
  struct Sample {
    int episode, frame;
  };
  struct Group {
    GroupFrames frames;  // candidates x (views x (H + 1)) frames of S x S x 3
    std::vector<float> labels, text;
    std::vector<float> rank_keys;  // what the ranking loss orders them by (reward_net.h: rank_keys)
    bool validation = false;
  };
  // The frames of candidates `picks` of group `g` into `frames` (one input each), their labels into
  // `labels`, their rank keys into `keys` (when not null) and the instruction into `text`; with
  // (dx, dy, gain) applied to all.
  void fill_group(const Group& g, const std::vector<int>& picks, float* frames, float* text, float* labels, float* keys,
                  int dx, int dy, float gain) const;
  // Fills `frames` (B x C x S x S), `text` (B x D) and `labels` for samples[begin, end); with
  // `augment`, each sample's frames are shifted and their brightness scaled by draws from it.
  // `aux` (B x (1 + kAuxValues): the phase, then the scaled values; phase -1 when the
  // episode has no states) may be null.
  void fill(const std::vector<Sample>& samples, size_t begin, size_t end, float* frames, float* text,
            float* labels, float* aux, std::mt19937_64* augment) const;
  // The named steps of train() (learned_trainer.cpp).
  struct Run;
  struct Epoch;
  void begin(Run& run, const TrainingJob& job) const;
  long train_epoch(Run& run, const TrainingJob& job, int epoch, TrainingProgress& progress) const;
  double train_batch(Run& run, Epoch& epoch, size_t begin, size_t end, double rate) const;
  double validation_mae(Run& run) const;
  double validation_order(Run& run) const;
  void end_epoch(Run& run, const TrainingJob& job, int epoch) const;
  // The learning rate of optimiser step `step` of `total`.
  [[nodiscard]] double rate_at(long step, long total) const;
  [[nodiscard]] std::string fingerprint() const;

  reward_inputs::InputSpec spec_;
  std::string arch_, schedule_;
  int epochs_, batch_, threads_, shift_;
  long epoch_samples_;
  double learning_rate_, weight_decay_, dropout_, brightness_, aux_weight_, warmup_;
  int group_batch_, group_candidates_;
  double rank_weight_, rank_gap_, rank_temperature_, rank_tie_slope_;
  std::uint64_t seed_;
  std::string init_;  // a model file to start from, or empty
  std::vector<Episode> episodes_;
  std::vector<Sample> train_, validation_;
  std::vector<Group> groups_;
  std::vector<int> train_groups_, validation_groups_;
};

}  // namespace densereward::learned
