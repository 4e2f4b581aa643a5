// Baseline scorers: what a reward model must beat. None of them looks at the images.
//   constant     the same value for every frame
//   time_linear  t / (T - 1) over the episode's frames (needs the episode length)
//   random       uniform in [0,1] from its own seed (reproducible)
#include <random>

#include "densereward/plugin.h"
#include "densereward/scorer.h"

namespace {

using namespace densereward;

class ConstantScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "constant";
  static constexpr const char* kDoc = "the same reward for every frame";
  static ParamList declare_params() {
    return {param_double("value", 0.5, 0.0, 1.0, "the reward returned for every frame")};
  }
  explicit ConstantScorer(const Params& p) : value_(p.get_double("value")) {}
  [[nodiscard]] bool needs_images() const override { return false; }
  Result<double> score(const ScoreInput&) override { return value_; }

 private:
  double value_;
};

class TimeLinearScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "time_linear";
  static constexpr const char* kDoc = "t / (T - 1): progress assumed linear in time";
  static ParamList declare_params() { return {}; }
  explicit TimeLinearScorer(const Params&) {}
  [[nodiscard]] bool needs_images() const override { return false; }
  Result<double> score(const ScoreInput& in) override {
    if (in.episode_length <= 0)
      return Status::error("time_linear needs the episode length, which this caller does not know");
    if (in.episode_length == 1) return 1.0;
    return static_cast<double>(in.frame_index) / static_cast<double>(in.episode_length - 1);
  }
};

class RandomScorer final : public Scorer {
 public:
  using Interface = Scorer;
  static constexpr const char* kName = "random";
  static constexpr const char* kDoc = "uniform random reward in [0,1], reproducible from its seed";
  static ParamList declare_params() {
    return {param_int("seed", 0, 0, {}, "seed of the scorer's own random stream")};
  }
  explicit RandomScorer(const Params& p) : rng_(static_cast<std::uint64_t>(p.get_int("seed"))) {}
  [[nodiscard]] bool needs_images() const override { return false; }
  Result<double> score(const ScoreInput&) override {
    return std::uniform_real_distribution<double>(0.0, 1.0)(rng_);
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace

DENSEREWARD_PLUGIN("baselines", "0.1.0", ConstantScorer, TimeLinearScorer, RandomScorer)
