#include "core/scene/image_region.h"

#include <cmath>

#include "core/scene/body_extent.h"

namespace densereward {

std::optional<Eigen::Vector2d> project_point(const CameraIntrinsics& k, const Pose& camera, const Vec3& world_point) {
  const Vec3 p = camera.inverse() * world_point;
  if (!(p.z() > 0)) return std::nullopt;
  return Eigen::Vector2d(k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy);
}

std::optional<ImageDisc> body_in_image(const CameraIntrinsics& k, const Pose& camera, const BodySpec& body,
                                       const Pose& pose) {
  Vec3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    const auto [l, h] = extent_along(body, pose, Vec3::Unit(a));
    if (!(l <= h)) return std::nullopt;  // no geometry
    lo[a] = l;
    hi[a] = h;
  }
  const Vec3 centre = (lo + hi) / 2;
  const double depth = (camera.inverse() * centre).z();
  const std::optional<Eigen::Vector2d> at = project_point(k, camera, centre);
  if (!at) return std::nullopt;
  return ImageDisc{at->x(), at->y(), k.fy * (hi - lo).norm() / 2 / depth};
}

}  // namespace densereward
