// dip_recover: for a collision the robot recovers from. The reward follows progress until the
// collision (anchor "dip_start"), falls while the collision lasts (to "dip_end"), then climbs
// again with the progress made after it, ending below the unperturbed value by `penalty`.
#include <cmath>

#include "densereward/curve_math.h"
#include "densereward/plugin.h"
#include "densereward/reward_curve.h"

namespace {

using namespace densereward;

class DipRecoverCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "dip_recover";
  static constexpr const char* kDoc =
      "drop during the collision (anchors dip_start, dip_end), climb again after it, end penalised";
  static ParamList declare_params() {
    return {param_double("dip_depth", 0.5, 0.0, 1.0, "fraction of the reward lost by the end of the collision"),
            param_double("penalty", 0.15, 0.0, 1.0, "how far below 1 a recovered episode ends")};
  }
  explicit DipRecoverCurve(const Params& p) : depth_(p.get_double("dip_depth")), penalty_(p.get_double("penalty")) {}

  Result<std::vector<double>> label(const CurveInput& in) const override {
    const auto a = in.anchors.find("dip_start"), b = in.anchors.find("dip_end");
    if (a == in.anchors.end() || b == in.anchors.end())
      return Status::error("dip_recover needs the anchors 'dip_start' and 'dip_end'");
    const long n = static_cast<long>(in.progress.size());
    if (n == 0) return std::vector<double>{};
    const long s = std::clamp<long>(a->second, 0, n - 1);
    const long e = std::clamp<long>(std::max(b->second, a->second + 1), s, n - 1);
    const std::vector<double> before = curve_math::running_max(in.progress);
    std::vector<double> out(static_cast<size_t>(n));
    for (long t = 0; t <= s; ++t) out[static_cast<size_t>(t)] = before[static_cast<size_t>(t)];
    const double r_start = out[static_cast<size_t>(s)];
    const double r_low = r_start * (1.0 - depth_);
    for (long t = s + 1; t <= e; ++t)
      out[static_cast<size_t>(t)] = r_start + (r_low - r_start) * static_cast<double>(t - s) / static_cast<double>(e - s);
    // After the collision: blend from the bottom of the dip toward the penalised progress, by how
    // much of the remaining progress has been made since.
    const double p_end = std::clamp(in.progress[static_cast<size_t>(e)], 0.0, 1.0);
    double best = p_end;
    const double goal = in.task_completed ? 1.0 - penalty_ : (1.0 - penalty_) * before.back();
    for (long t = e + 1; t < n; ++t) {
      best = std::max(best, std::clamp(in.progress[static_cast<size_t>(t)], 0.0, 1.0));
      const double w = p_end < 1.0 ? (best - p_end) / (1.0 - p_end) : 1.0;
      out[static_cast<size_t>(t)] = r_low + (std::max(goal, r_low) - r_low) * std::clamp(w, 0.0, 1.0);
    }
    if (in.task_completed) out.back() = std::max(goal, r_low);
    return out;
  }

 private:
  double depth_, penalty_;
};

}  // namespace

DENSEREWARD_PLUGIN("dip_recover", "0.1.0", DipRecoverCurve)
