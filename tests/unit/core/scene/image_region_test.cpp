// Where a camera's image shows a point or a body (core/scene/image_region.h): the pinhole model of
// the renderers (x right, y down, z forward), nothing behind the camera, a body's disc around its
// geometry.
#include "core/scene/image_region.h"

#include <gtest/gtest.h>

#include <cmath>

namespace densereward {
namespace {

// A camera at the origin looking along world +x, image right = world -y, image down = world -z.
Pose camera() {
  Pose c = Pose::Identity();
  Eigen::Matrix3d r;
  r.col(0) = -Vec3::UnitY();
  r.col(1) = -Vec3::UnitZ();
  r.col(2) = Vec3::UnitX();
  c.linear() = r;
  return c;
}

CameraIntrinsics intrinsics() {
  CameraIntrinsics k;
  k.fx = k.fy = 100;
  k.cx = k.cy = 50;
  k.width = k.height = 100;
  return k;
}

TEST(ImageRegion, PointsProjectThroughThePinholeAndNothingBehindIt) {
  const auto centre = project_point(intrinsics(), camera(), Vec3(2, 0, 0));
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->x(), 50, 1e-12);
  EXPECT_NEAR(centre->y(), 50, 1e-12);
  const auto right_up = project_point(intrinsics(), camera(), Vec3(2, -0.2, 0.1));  // right of and above the axis
  ASSERT_TRUE(right_up);
  EXPECT_NEAR(right_up->x(), 60, 1e-12);
  EXPECT_NEAR(right_up->y(), 45, 1e-12);
  EXPECT_FALSE(project_point(intrinsics(), camera(), Vec3(-1, 0, 0)));
  EXPECT_FALSE(project_point(intrinsics(), camera(), Vec3(0, 0.3, 0)));  // in the camera's plane
}

TEST(ImageRegion, ABodysDiscHoldsItsGeometryAtItsCentresDepth) {
  BodySpec ball;
  Geometry sphere;
  sphere.type = Geometry::Type::kSphere;
  sphere.size = Vec3(0.05, 0, 0);
  ball.geoms = {sphere};
  Pose at = Pose::Identity();
  at.translation() = Vec3(2, -0.2, 0.1);
  const auto d = body_in_image(intrinsics(), camera(), ball, at);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->x, 60, 1e-9);
  EXPECT_NEAR(d->y, 45, 1e-9);
  // The box around the ball is 0.1 m a side: its sphere's radius 0.05 sqrt(3) m, 2 m away.
  EXPECT_NEAR(d->radius, 100 * 0.05 * std::sqrt(3.0) / 2, 1e-9);
  at.translation() = Vec3(-2, 0, 0);
  EXPECT_FALSE(body_in_image(intrinsics(), camera(), ball, at));
  EXPECT_FALSE(body_in_image(intrinsics(), camera(), BodySpec{}, Pose::Identity()));  // no geometry
}

}  // namespace
}  // namespace densereward
