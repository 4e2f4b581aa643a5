#include "core/dataset/ee_actions.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace densereward {

EeActions ee_delta_actions(const std::vector<FrameRecord>& frames) {
  EeActions out;
  out.values.reserve(frames.size() * 7);
  double widest = 0.0;
  for (const FrameRecord& f : frames)
    if (f.action.size() > 0) widest = std::max(widest, f.action[f.action.size() - 1]);
  double command = widest;  // a frame without a command keeps the one before it
  for (size_t t = 0; t < frames.size(); ++t) {
    const FrameRecord& f = frames[t];
    double a[7] = {0, 0, 0, 0, 0, 0, 0};
    if (t + 1 < frames.size()) {
      const Pose& from = f.ee_pose;
      const Pose& to = frames[t + 1].ee_pose;
      const Vec3 dp = (to.translation() - from.translation()) / kPositionScale;
      const Eigen::AngleAxisd turn(to.linear() * from.linear().transpose());
      const Vec3 dr = turn.axis() * turn.angle() / kRotationScale;
      for (int i = 0; i < 3; ++i) {
        a[i] = dp[i];
        a[3 + i] = std::isfinite(dr[i]) ? dr[i] : 0.0;
      }
    }
    bool clipped = false;
    for (int i = 0; i < 6; ++i) {
      if (std::abs(a[i]) > 1.0) clipped = true;
      a[i] = std::clamp(a[i], -1.0, 1.0);
    }
    if (f.action.size() > 0) command = f.action[f.action.size() - 1];
    a[6] = command < 0.5 * widest ? 1.0 : -1.0;
    out.clipped_frames += clipped ? 1 : 0;
    for (double v : a) out.values.push_back(static_cast<float>(v));
  }
  return out;
}

}  // namespace densereward
