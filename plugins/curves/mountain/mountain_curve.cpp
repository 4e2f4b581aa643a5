// mountain: rise with measured progress up to the failure event, then decay toward a floor.
// Used by collision, miss and fall: the episode made real progress, then lost it for good.
#include <algorithm>
#include <cmath>

#include "densereward/curve_math.h"
#include "densereward/plugin.h"
#include "densereward/reward_curve.h"

namespace {

using namespace densereward;

class MountainCurve final : public RewardCurve {
 public:
  using Interface = RewardCurve;
  static constexpr const char* kName = "mountain";
  static constexpr const char* kDoc =
      "rise with progress to the failure event (anchor 'failure'), then decay to a floor";
  static ParamList declare_params() {
    return {param_double("half_life", 0.8, 0.01, 100.0,
                         "seconds after the failure event for the reward to fall halfway to the floor"),
            param_double("floor", 0.0, 0.0, 1.0, "value the reward decays toward"),
            param_double("max_peak", 0.95, 0.0, 1.0,
                         "cap on the peak, so that a failure never reads as a completed task")};
  }
  explicit MountainCurve(const Params& p)
      : half_life_(p.get_double("half_life")), floor_(p.get_double("floor")),
        max_peak_(p.get_double("max_peak")) {
    if (floor_ > max_peak_) throw std::invalid_argument("floor must not exceed max_peak");
  }

  Result<std::vector<double>> label(const CurveInput& in) const override {
    auto it = in.anchors.find("failure");
    if (it == in.anchors.end())
      return Status::error("mountain curve needs the anchor 'failure' (the failure event's frame)");
    const long n = static_cast<long>(in.progress.size());
    const long f = std::clamp<long>(it->second, 0, std::max<long>(n - 1, 0));
    std::vector<double> out = curve_math::running_max(in.progress);
    for (long t = 0; t <= f && t < n; ++t) out[t] = std::min(out[t], max_peak_);
    const double peak = n > 0 ? out[f] : 0.0;
    const double low = std::min(floor_, peak);
    for (long t = f + 1; t < n; ++t) {
      const double elapsed = static_cast<double>(t - f) * in.frame_dt;
      out[t] = low + (peak - low) * std::exp2(-elapsed / half_life_);
    }
    return out;
  }

 private:
  double half_life_, floor_, max_peak_;
};

}  // namespace

DENSEREWARD_PLUGIN("mountain", "0.1.0", MountainCurve)
