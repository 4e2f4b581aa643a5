// Where a body's geometry lies (core/scene/body_extent.h): exact extents for each kind of
// geometry, and a mesh judged by its vertices wherever its author put the origin.
#include "core/scene/body_extent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace densereward {
namespace {

Pose at(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Vec3(x, y, z);
  return p;
}

TEST(BodyExtent, EachGeometryByItsShape) {
  BodySpec b;
  Geometry box;
  box.type = Geometry::Type::kBox;
  box.size = Vec3(0.1, 0.2, 0.04);
  b.geoms = {box};
  auto [lo, hi] = z_extent(b, at(0, 0, 1));
  EXPECT_NEAR(lo, 0.98, 1e-12);
  EXPECT_NEAR(hi, 1.02, 1e-12);
  Pose tilted = at(0, 0, 1);
  tilted.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()).toRotationMatrix();  // y now vertical
  std::tie(lo, hi) = z_extent(b, tilted);
  EXPECT_NEAR(hi - lo, 0.2, 1e-12);

  Geometry cyl;  // radius 0.03, length 0.1 along local z, lying on its side
  cyl.type = Geometry::Type::kCylinder;
  cyl.size = Vec3(0.03, 0.1, 0);
  b.geoms = {cyl};
  Pose lying = at(0, 0, 0.5);
  lying.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()).toRotationMatrix();
  std::tie(lo, hi) = z_extent(b, lying);
  EXPECT_NEAR(lo, 0.47, 1e-12);
  EXPECT_NEAR(hi, 0.53, 1e-12);

  // A mesh whose origin is far from its vertices (a downloaded asset): judged by the vertices.
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0.2f, 0.f, 0.10f}, {0.2f, 0.f, 0.15f}, {0.25f, 0.05f, 0.12f}};
  mesh->faces = {{0, 1, 2}};
  Geometry m;
  m.type = Geometry::Type::kMesh;
  m.mesh = mesh;
  m.origin = at(0, 0, 0.01);
  b.geoms = {m};
  std::tie(lo, hi) = z_extent(b, at(0, 0, 0.7));
  EXPECT_NEAR(lo, 0.81, 1e-6);
  EXPECT_NEAR(hi, 0.86, 1e-6);
}

// A container whose mesh lies beside its origin (a downloaded asset): the region Place is measured
// to is the middle of its geometry, not the origin.
TEST(BodyExtent, TheHorizontalCentreOfAnOffCentreMesh) {
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->vertices = {{0.10f, -0.05f, 0.f}, {0.30f, -0.05f, 0.f}, {0.30f, 0.15f, 0.f}, {0.10f, 0.15f, 0.06f}};
  mesh->faces = {{0, 1, 2}, {0, 2, 3}};
  Geometry m;
  m.type = Geometry::Type::kMesh;
  m.mesh = mesh;
  BodySpec basket;
  basket.geoms = {m};
  const Vec3 c = horizontal_centre(basket);
  EXPECT_NEAR(c.x(), 0.20, 1e-6);
  EXPECT_NEAR(c.y(), 0.05, 1e-6);
  EXPECT_EQ(c.z(), 0.0) << "the origin's height is kept";
  Geometry box;  // a centred box: its centre is its origin
  box.type = Geometry::Type::kBox;
  box.size = Vec3(0.2, 0.16, 0.01);
  basket.geoms = {box};
  EXPECT_NEAR(horizontal_centre(basket).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace densereward
