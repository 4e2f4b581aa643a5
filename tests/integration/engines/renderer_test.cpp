// The headless renderer: deterministic images, objects where the camera model projects them,
// metric depth that back-projects onto the table, cameras that ride on their link.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <thread>

#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

using testing::pipeline;

struct Rendered {
  WorldSpec world;
  PluginPtr<PhysicsBackend> physics;
  PluginPtr<Renderer> renderer;
  std::vector<Pose> links, bodies;
};

Rendered make(std::uint64_t seed) {
  auto& pl = pipeline();
  Rendered r;
  r.world = pl.world(seed);
  r.physics = pl.physics();
  EXPECT_TRUE(r.physics->build(r.world).is_ok());
  r.renderer = pl.renderer();
  const Status s = r.renderer->build(r.world, pl.factory.cameras());
  EXPECT_TRUE(s.is_ok()) << s.message();
  r.physics->poses(r.links, r.bodies);
  return r;
}

Eigen::Vector2d project(const Renderer& r, int cam, const Vec3& world_point) {
  const CameraIntrinsics k = r.intrinsics(cam);
  const Vec3 p = r.camera_pose(cam).inverse() * world_point;
  return {k.fx * p.x() / p.z() + k.cx, k.fy * p.y() / p.z() + k.cy};
}

TEST(Renderer, SameStateSameBytes) {
  Rendered a = make(11), b = make(11);
  for (int cam = 0; cam < 2; ++cam) {
    Image ia, ib;
    DepthImage da, db;
    ASSERT_TRUE(a.renderer->render(a.links, a.bodies, cam, ia, &da).is_ok());
    ASSERT_TRUE(b.renderer->render(b.links, b.bodies, cam, ib, &db).is_ok());
    EXPECT_EQ(ia.pixels, ib.pixels) << cam;
    EXPECT_EQ(da.metres, db.metres) << cam;
    EXPECT_EQ(ia.width, 224);
  }
}

TEST(Renderer, ObjectAppearsWhereItsPositionProjects) {
  Rendered r = make(12);
  const int obj = testing::body_index(r.world, "object");
  Image with, without;
  ASSERT_TRUE(r.renderer->render(r.links, r.bodies, 0, with, nullptr).is_ok());
  std::vector<Pose> moved = r.bodies;
  moved[static_cast<size_t>(obj)].translation() += Vec3(0, 0, -5);  // under the floor
  ASSERT_TRUE(r.renderer->render(r.links, moved, 0, without, nullptr).is_ok());
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const size_t i = (static_cast<size_t>(y) * with.width + x) * 3;
      int diff = 0;
      for (int c = 0; c < 3; ++c) diff += std::abs(int(with.pixels[i + c]) - int(without.pixels[i + c]));
      if (diff > 30) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  ASSERT_GT(n, 20) << "the object covers almost no pixels";
  // Its image centroid is near the projection of its centre of volume.
  const Vec3 centre = r.bodies[static_cast<size_t>(obj)] * r.world.bodies[static_cast<size_t>(obj)].inertial.com;
  const Eigen::Vector2d uv = project(*r.renderer, 0, centre);
  EXPECT_NEAR(sx / n, uv.x(), 5.0);
  EXPECT_NEAR(sy / n, uv.y(), 5.0);
}

TEST(Renderer, DepthBackProjectsToTheTablePlane) {
  Rendered r = make(13);
  // Hide everything but the table so that every sampled table point is visible.
  std::vector<Pose> bodies = r.bodies;
  for (size_t i = 0; i < bodies.size(); ++i)
    if (r.world.bodies[i].name != "table") bodies[i].translation() += Vec3(0, 0, -20);
  std::vector<Pose> links = r.links;
  for (Pose& l : links) l.translation() += Vec3(0, 0, -20);
  Image rgb;
  DepthImage depth;
  ASSERT_TRUE(r.renderer->render(links, bodies, 0, rgb, &depth).is_ok());
  const CameraIntrinsics k = r.renderer->intrinsics(0);
  const Pose cam = r.renderer->camera_pose(0);
  int checked = 0;
  double worst = 0;
  for (double x = 0.2; x <= 0.8; x += 0.1)
    for (double y = -0.4; y <= 0.4; y += 0.1) {
      const Eigen::Vector2d uv = project(*r.renderer, 0, Vec3(x, y, 0));
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
      const double z = depth.metres[static_cast<size_t>(v) * k.width + u];
      const Vec3 p = cam * Vec3((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z);
      worst = std::max(worst, std::abs(p.z()));
      ++checked;
    }
  EXPECT_GT(checked, 30);
  EXPECT_LT(worst, 0.005) << "back-projected table points leave the plane z = 0";
}

TEST(Renderer, WristCameraRidesOnTheHand) {
  Rendered r = make(14);
  Image a;
  ASSERT_TRUE(r.renderer->render(r.links, r.bodies, 1, a, nullptr).is_ok());
  const Pose before = r.renderer->camera_pose(1);
  std::vector<Pose> links = r.links;
  for (Pose& l : links) l.translation() += Vec3(0.05, 0.0, 0.0);
  ASSERT_TRUE(r.renderer->render(links, r.bodies, 1, a, nullptr).is_ok());
  const Pose after = r.renderer->camera_pose(1);
  EXPECT_NEAR((after.translation() - before.translation()).x(), 0.05, 1e-6);
}

TEST(Renderer, RefusesACameraOnAnUnknownLink) {
  auto& pl = pipeline();
  auto renderer = pl.renderer();
  CameraSpec cam;
  cam.name = "lost";
  cam.mount = "no_such_link";
  const Status s = renderer->build(pl.world(1), {cam});
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.message().find("mounted on 'no_such_link'"), std::string::npos) << s.message();
}

long resident_kb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  long value = 0;
  while (in >> key) {
    if (key == "VmRSS:") {
      in >> value;
      return value;
    }
    in.ignore(1 << 20, '\n');
  }
  return 0;
}

// The generator rebuilds the renderer for every episode; each build must free the last one's
// model, scene and GL objects (they once stayed, about 17 MB an episode).
TEST(Renderer, RebuildingForEveryEpisodeKeepsMemoryFlat) {
  Rendered r = make(15);
  Image img;
  auto rebuild = [&](int times) {
    for (int i = 0; i < times; ++i) {
      ASSERT_TRUE(r.renderer->build(r.world, pipeline().factory.cameras()).is_ok());
      ASSERT_TRUE(r.renderer->render(r.links, r.bodies, 0, img, nullptr).is_ok());
    }
  };
  rebuild(5);
  const long before = resident_kb();
  rebuild(40);
  const long grown_mb = (resident_kb() - before) / 1024;
  EXPECT_LT(grown_mb, 40) << "40 rebuilds grew resident memory by " << grown_mb << " MB";
}

// Workers each own a renderer in their own thread: both draw the bytes one renderer draws.
TEST(Renderer, RenderersInTwoThreadsDrawTheSameImages) {
  Rendered ref = make(16);
  Image expected;
  ASSERT_TRUE(ref.renderer->render(ref.links, ref.bodies, 0, expected, nullptr).is_ok());
  std::vector<Image> got(2);
  std::vector<std::string> errors(2);
  std::vector<PluginPtr<Renderer>> renderers;
  for (int k = 0; k < 2; ++k) renderers.push_back(pipeline().renderer());
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&, k] {
      for (int i = 0; i < 3; ++i) {
        Status s = renderers[static_cast<size_t>(k)]->build(ref.world, pipeline().factory.cameras());
        if (s) s = renderers[static_cast<size_t>(k)]->render(ref.links, ref.bodies, 0, got[static_cast<size_t>(k)], nullptr);
        if (!s) errors[static_cast<size_t>(k)] = s.message();
      }
    });
  for (auto& t : threads) t.join();
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(errors[static_cast<size_t>(k)], "") << k;
    EXPECT_EQ(got[static_cast<size_t>(k)].pixels, expected.pixels) << "thread " << k;
  }
}

// Spheres and cylinders get fewer segments in small images (the `slices` parameter's default,
// for MPC's candidates at a scorer's input size): a 96 px frame then looks like one drawn with
// MuJoCo's 28 segments to within a grey level on average, while at 224 px (datasets) nothing
// changes at all.
TEST(Renderer, SmallImagesDrawFewerSegmentsAndLookTheSame) {
  auto& pl = pipeline();
  const WorldSpec world = pl.world(17);
  PluginPtr<PhysicsBackend> physics = pl.physics();
  ASSERT_TRUE(physics->build(world).is_ok());
  std::vector<Pose> links, bodies;
  physics->poses(links, bodies);
  auto draw = [&](int side, std::int64_t slices, int cam) {
    Params p = pl.config.require("renderer").params;
    p.set("slices", slices);
    PluginPtr<Renderer> r = pl.registry.create<Renderer>(*pl.config.require("renderer").factory, p);
    std::vector<CameraSpec> cams = pl.factory.cameras();
    for (CameraSpec& c : cams) c.width = c.height = side;
    Status s = r->build(world, cams);
    Image img;
    if (s) s = r->render(links, bodies, cam, img, nullptr);
    EXPECT_TRUE(s.is_ok()) << s.message();
    return img;
  };
  for (int cam = 0; cam < 2; ++cam) {
    EXPECT_EQ(draw(224, 0, cam).pixels, draw(224, 28, cam).pixels) << "camera " << cam;
    const Image fewer = draw(96, 0, cam), full = draw(96, 28, cam);
    ASSERT_EQ(fewer.pixels.size(), full.pixels.size());
    double sum = 0;
    for (size_t i = 0; i < full.pixels.size(); ++i) sum += std::abs(int(fewer.pixels[i]) - int(full.pixels[i]));
    const double mean = sum / static_cast<double>(full.pixels.size());
    EXPECT_GT(mean, 0.0) << "camera " << cam << ": the 96 px frame was drawn with the default segments";
    EXPECT_LT(mean, 1.0) << "camera " << cam << ": fewer segments changed the 96 px frame by " << mean << " grey levels";
  }
}

}  // namespace
}  // namespace densereward
