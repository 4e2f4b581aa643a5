// fall: during Move the wrist is shaken with random rotations and the grip eases off to a light
// squeeze (a fixed 10 N grip holds every library object through any motion the arm can make, so
// shaking alone would not drop it), until the object falls. The episode ends a second after the
// drop. Valid only when the object had been held above a stricter height during transport before
// it dropped, and did not fall into the container. Default curve: mountain, peaking at the drop.
#include <cmath>
#include <random>

#include "densereward/episode_checks.h"
#include "densereward/failure_mode.h"
#include "densereward/plugin.h"

namespace {

using namespace densereward;

class FallMode final : public FailureMode {
 public:
  using Interface = FailureMode;
  static constexpr const char* kName = "fall";
  static constexpr const char* kDoc = "random wrist rotations while moving until the held object falls";
  static ParamList declare_params() {
    return {param_double("amplitude_min", 0.4, 0.0, 3.0, "least rotation amplitude (rad)"),
            param_double("amplitude_max", 1.0, 0.0, 3.0, "greatest rotation amplitude (rad)"),
            param_double("frequency_min", 1.5, 0.1, 10.0, "least shake frequency (Hz)"),
            param_double("frequency_max", 3.0, 0.1, 10.0, "greatest shake frequency (Hz)"),
            param_double("squeeze", 0.0015, 0.0, 0.02, "finger closure beyond the object while shaking (m)"),
            param_double("hold_height", 0.08, 0.0, 1.0, "validity: height the object must have been held at (m)")};
  }
  explicit FallMode(const Params& p)
      : a_lo_(p.get_double("amplitude_min")), a_hi_(p.get_double("amplitude_max")),
        f_lo_(p.get_double("frequency_min")), f_hi_(p.get_double("frequency_max")), squeeze_(p.get_double("squeeze")),
        hold_height_(p.get_double("hold_height")) {
    if (a_lo_ > a_hi_ || f_lo_ > f_hi_) throw std::invalid_argument("a minimum exceeds its maximum");
  }

  void on_episode_start(EpisodeContext& ctx) override {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    amplitude_ = a_lo_ + (a_hi_ - a_lo_) * u(*ctx.rng);
    frequency_ = f_lo_ + (f_hi_ - f_lo_) * u(*ctx.rng);
    phase_ = 2 * M_PI * u(*ctx.rng);
    start_ = -1;
    dropped_ = false;
  }

  void on_control(EpisodeContext& ctx, JointCommand& cmd) override {
    // The wrist: the arm's last two joints, whatever the arm (the Panda's 6 and 7 of 7).
    const Eigen::Index n = cmd.positions.size();
    if (ctx.phase != Phase::kMove || dropped_ || n < 2) return;
    if (start_ < 0) start_ = ctx.time;
    const double t = ctx.time - start_;
    const double ramp = std::min(1.0, t / 0.3);  // no step into the shake
    cmd.positions[n - 1] += ramp * amplitude_ * std::sin(2 * M_PI * frequency_ * t + phase_);
    cmd.positions[n - 2] += ramp * 0.5 * amplitude_ * std::sin(2 * M_PI * frequency_ * 1.3 * t);
    cmd.velocities.setZero();
    cmd.gripper_opening = std::max(ctx.gripper_opening - squeeze_, 0.0);
  }

  Reaction on_event(EpisodeContext&, const Event& e) override {
    if (e.type != events::kDrop) return Reaction::kContinue;
    dropped_ = true;
    return Reaction::kEnd;
  }

  Verdict validate(const EpisodeRecord& r) const override {
    const auto drop = checks::frame_of(r, events::kDrop);
    if (!drop) return Verdict::reject("object not dropped");
    const auto move = checks::frame_of(r, events::kMoveStart);
    if (!move || checks::max_rise(r, *move, *drop) < hold_height_) return Verdict::reject("object not held high before the drop");
    if (checks::final_distance_to_container(r) < 0.08) return Verdict::reject("object fell into the container");
    return Verdict::accept();
  }

  CurveRequest curve(const EpisodeRecord& r) const override {
    return CurveRequest::at_event("mountain", r.events, events::kDrop);
  }

 private:
  double a_lo_, a_hi_, f_lo_, f_hi_, squeeze_, hold_height_;
  double amplitude_ = 0, frequency_ = 1, phase_ = 0, start_ = -1;
  bool dropped_ = false;
};

}  // namespace

DENSEREWARD_PLUGIN("fall", "0.1.0", FallMode)
