// smooth: small Gaussian joint noise on every control command; the task still completes, but the
// motion is jittery. Valid when it completes (the success checks). Default curve: scaled, the
// success curve times 1 - max_penalty * sigma / sigma_max, so the penalty grows with the noise.
#include <random>

#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class SmoothMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "smooth";
  static constexpr const char* kDoc = "Gaussian joint noise every control step; completes with a scaled-down reward";
  static ParamList declare_params() {
    return {param_double("sigma_min", 0.001, 0.0, 0.2, "least noise standard deviation (rad)"),
            param_double("sigma_max", 0.004, 0.0, 0.2, "greatest noise standard deviation (rad)"),
            param_double("max_penalty", 0.4, 0.0, 1.0, "reward lost at sigma_max (the scale is 1 - this)"),
            param_double("min_lift_height", 0.05, 0.0, 1.0, "validity: rise of the object after the grasp (m)"),
            param_double("place_tolerance", 0.08, 0.0, 1.0, "validity: final distance from the container (m)")};
  }
  explicit SmoothMode(const Params& p)
      : lo_(p.get_double("sigma_min")), hi_(p.get_double("sigma_max")), max_penalty_(p.get_double("max_penalty")),
        min_lift_(p.get_double("min_lift_height")), tolerance_(p.get_double("place_tolerance")) {
    if (lo_ > hi_) throw std::invalid_argument("sigma_min must not exceed sigma_max");
  }

  void on_episode_start(EpisodeContext& ctx) override {
    sigma_ = std::uniform_real_distribution<double>(lo_, hi_)(*ctx.rng);
  }

  void on_control(EpisodeContext& ctx, JointCommand& cmd) override {
    std::normal_distribution<double> noise(0.0, sigma_);
    for (Eigen::Index i = 0; i < cmd.positions.size(); ++i) cmd.positions[i] += noise(*ctx.rng);
  }

  Verdict validate(const EpisodeRecord& r) const override {
    const std::string why = checks::unplaced_reason(r, min_lift_, tolerance_);
    return why.empty() ? Verdict::accept() : Verdict::reject(why);
  }

  CurveRequest curve(const EpisodeRecord&) const override {
    CurveRequest c;
    c.curve = "scaled";
    c.values["scale"] = 1.0 - max_penalty_ * (hi_ > 0 ? sigma_ / hi_ : 0.0);
    c.values["sigma"] = sigma_;
    return c;
  }

 private:
  double lo_, hi_, max_penalty_, min_lift_, tolerance_;
  double sigma_ = 0;
};

}  // namespace

DENSEREWARD_PLUGIN("smooth", "0.1.0", SmoothMode)
