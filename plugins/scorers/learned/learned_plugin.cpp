// The `learned` plugin: the learned visual reward model's scorer and its trainer (libtorch, CPU).
//   scorer  learned   scores frames with a model file written by the trainer
//   trainer learned_trainer   fits the model to a dataset (`densereward train`)

#include "densereward/plugin.h"
#include "densereward/scorer.h"
#include "learned_trainer.h"
#include "reward_net.h"

namespace {

using namespace densereward;
using densereward::learned::LearnedTrainer;
using densereward::learned::RewardNet;

class LearnedScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "learned";
  static constexpr const char* kDoc = "the learned visual reward model (libtorch, CPU); `densereward train` makes its model";
  static ParamList declare_params() {
    return {param_string("model", "", "model file written by `densereward train`"),
            param_strings("ensemble", {},
                          "more model files of the same architecture and inputs as `model`: the score is the mean "
                          "of all their rewards (less of any one training's noise; each costs a forward pass)"),
            param_int("history", -1, -1, 3, "history frames the model must take (-1: whatever it was trained with)"),
            param_double("history_stride", -1.0, -1.0, 60.0,
                         "seconds between history frames the model must take (-1: what it was trained with)"),
            param_strings("cameras", {}, "cameras the model must see, in order (empty: what it was trained on)"),
            param_int("threads", 1, 1, 256, "CPU threads libtorch may use"),
            param_int("batch", 64, 1, 4096, "frames per forward pass in a batch call"),
            param_bool("native_size", true,
                       "let callers that render (MPC) render at the model's input size instead of resizing "
                       "(faster; unlike training's area-averaged frames, such frames are not anti-aliased)")};
  }

  explicit LearnedScorer(const Params& p)
      : path_(reward_inputs::model_path(p, "a model file (make one with `densereward train`)")),
        batch_(static_cast<int>(p.get_int("batch"))),
        native_size_(p.get_bool("native_size")) {
    net_ = learned::load_model(path_);
    const int wanted = static_cast<int>(p.get_int("history"));
    if (wanted >= 0 && wanted != net_->spec.history)
      throw std::invalid_argument("scorer.history is " + std::to_string(wanted) + " but " + path_ + " was trained with " +
                                  std::to_string(net_->spec.history) +
                                  " history frames (leave scorer.history at -1 to take the model's)");
    reward_inputs::check_scorer_keys(p, net_->spec, path_);
    for (const std::string& name : p.get_strings("ensemble")) {
      const std::string file = reward_inputs::config_relative(p, name);
      RewardNet member = learned::load_model(file);
      const std::string have = learned::describe_inputs(member->arch, member->spec);
      const std::string want = learned::describe_inputs(net_->arch, net_->spec);
      if (have != want)
        throw std::invalid_argument("scorer.ensemble: " + file + " is a model of " + have + "; " + path_ +
                                    " (scorer.model) is " + want);
      members_.push_back(member);
    }
    torch::set_num_threads(static_cast<int>(p.get_int("threads")));
  }

  [[nodiscard]] int history_length() const override { return net_->spec.history; }
  [[nodiscard]] double history_stride() const override { return net_->spec.stride; }
  [[nodiscard]] int preferred_image_size() const override { return native_size_ ? net_->spec.size : 0; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return net_->spec.cameras; }

  Result<double> score(const ScoreInput& input) override { return score_batch({&input, 1}).front(); }

  std::vector<Result<double>> score_batch(std::span<const ScoreInput> inputs) override {
    const auto& spec = net_->spec;
    return reward_inputs::score_in_batches(inputs, spec, batch_, [&](std::vector<float>& frames, std::vector<float>& text, int n) {
      torch::InferenceMode inference;
      const torch::Tensor f = torch::from_blob(frames.data(), {n, spec.channels(), spec.size, spec.size});
      const torch::Tensor t = torch::from_blob(text.data(), {n, spec.text_dim});
      torch::Tensor r = net_->forward(f, t);
      for (RewardNet& m : members_) r = r + m->forward(f, t);
      r = (r / static_cast<double>(members_.size() + 1)).contiguous();  // one model: divided by 1, exactly
      return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + n);
    });
  }

 private:
  std::string path_;
  int batch_;
  bool native_size_;
  RewardNet net_{nullptr};
  std::vector<RewardNet> members_;  // scorer.ensemble: averaged with net_
};

}  // namespace

DENSEREWARD_PLUGIN("learned", "0.1.0", LearnedScorer, LearnedTrainer)
