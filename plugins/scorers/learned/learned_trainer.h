// The `learned_trainer` trainer: fits RewardNet (reward_net.h) to labelled episodes on the CPU with
// AdamW on the squared error, one sample per labelled frame, with random shifts and brightness
// changes of the frames and dropout against over-fitting, and writes the model file the `learned`
// scorer loads: the epoch with the lowest validation MAE. Deterministic for a seed and thread count: the network's initial weights come from
// torch's seeded generator, and each epoch's sample order, augmentation and dropout masks from
// generators seeded by the epoch, so a resumed run continues exactly where the killed one stood.
#pragma once

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "densereward/params.h"
#include "densereward/reward_trainer.h"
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
  [[nodiscard]] int frame_stride() const override { return spec_.stride; }
  Status add_episode(const TrainingEpisode& episode) override;
  Result<TrainingResult> train(const TrainingJob& job) override;
  Status export_model(const std::string& model_path, const std::string& format, const std::string& out_path) override;

 private:
  struct Episode {
    std::vector<std::uint8_t> pixels;  // frames x S x S x 3
    std::vector<float> rewards, text;
    bool validation = false;
  };
  struct Sample {
    int episode, frame;
  };
  // Fills `frames` (B x C x S x S), `text` (B x D) and `labels` for samples[begin, end); with
  // `augment`, each sample's frames are shifted and their brightness scaled by draws from it.
  void fill(const std::vector<Sample>& samples, size_t begin, size_t end, float* frames, float* text,
            float* labels, std::mt19937_64* augment) const;
  [[nodiscard]] std::string fingerprint() const;

  reward_inputs::InputSpec spec_;
  int epochs_, batch_, threads_, shift_;
  long epoch_samples_;
  double learning_rate_, weight_decay_, dropout_, brightness_;
  std::uint64_t seed_;
  std::vector<Episode> episodes_;
  std::vector<Sample> train_, validation_;
};

}  // namespace densereward::learned
