// Appearance randomisation (configs/randomized.yaml) as a user relies on it: the same seed draws
// the same bytes, another engine draws the same scene, the cameras stored per episode project a
// point to the pixel where it is drawn, an object the jittered camera cannot see rejects the
// episode; and every object of the shipped library loads and rests on the table.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <unistd.h>

#include <filesystem>
#include <iostream>

#include "core/common/json.h"
#include "core/dataset/hdf5_writer.h"
#include "core/episode/episode_runner.h"
#include "core/pipeline/plugin_set.h"
#include "integration/support/world_fixture.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

// configs/randomized.yaml with small images, and `more` overrides.
struct Randomized {
  explicit Randomized(std::vector<std::string> more = {})
      : registry({DR_PLUGIN_DIR}),
        config(PipelineConfig::load(std::string(DR_SOURCE_DIR) + "/configs/randomized.yaml", overrides(more), registry)),
        factory(config.world()) {}
  static std::vector<Override> overrides(const std::vector<std::string>& more) {
    std::vector<Override> o;
    for (const char* s : {"cameras.0.width=96", "cameras.0.height=96", "cameras.1.width=64", "cameras.1.height=64"})
      o.push_back(parse_override(s));
    for (const std::string& s : more) o.push_back(parse_override(s));
    return o;
  }
  template <class I>
  PluginPtr<I> make(const std::string& key) {
    return testing::create_block<I>(registry, config, key);
  }
  PluginRegistry registry;
  PipelineConfig config;
  WorldFactory factory;
};

Randomized& randomized() {
  static Randomized r;
  return r;
}

// Every camera's image of the world of `seed` as it is built (before any step).
std::vector<Image> images_of(Randomized& r, std::uint64_t seed, const std::string& physics = "",
                             std::string* record = nullptr) {
  SceneInstance scene;
  const WorldSpec world = r.factory.make(seed, scene);
  if (record) *record = scene.appearance;
  auto engine = physics.empty() ? r.make<PhysicsBackend>("physics")
                                : testing::create_with_defaults<PhysicsBackend>(r.registry, physics);
  EXPECT_TRUE(engine->build(world).is_ok());
  std::vector<Pose> links, bodies;
  engine->poses(links, bodies);
  auto renderer = r.make<Renderer>("renderer");
  const Status built = renderer->build(world, scene.cameras);
  EXPECT_TRUE(built.is_ok()) << built.message();
  std::vector<Image> out(scene.cameras.size());
  for (size_t c = 0; c < out.size(); ++c)
    EXPECT_TRUE(renderer->render(links, bodies, static_cast<int>(c), out[c], nullptr).is_ok());
  return out;
}

TEST(Appearance, TheSameSeedDrawsTheSameBytesAndAnotherSeedAnotherScene) {
  Randomized& r = randomized();
  std::string ra, rb, rc;
  const std::vector<Image> a = images_of(r, 21, "", &ra), b = images_of(r, 21, "", &rb), c = images_of(r, 22, "", &rc);
  ASSERT_EQ(a.size(), 2u);
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].pixels, b[k].pixels) << "camera " << k;
    EXPECT_NE(a[k].pixels, c[k].pixels) << "camera " << k;
  }
  EXPECT_EQ(ra, rb);
  EXPECT_NE(ra, rc);
  // What was drawn is recorded: a texture on the table, the lights, the jittered exterior camera.
  const Json rec = Json::parse(ra);
  EXPECT_TRUE(rec["bodies"][0].contains("texture")) << ra;
  EXPECT_GE(rec["lights"].size(), 1u);
  const Json& exterior = rec["cameras"][0];
  EXPECT_NE(exterior["position"][0].get<double>(), 1.3) << "the exterior camera is jittered";
  EXPECT_NEAR(exterior["position"][0].get<double>(), 1.3, 0.08 + 1e-9);
  EXPECT_EQ(rec["cameras"][1]["position"][0].get<double>(), 0.055) << "a mounted camera keeps its pose";
}

// The draw is the config's and the seed's, never the engine's: Bullet's and Simbody's worlds of a
// seed look exactly like MuJoCo's, pixel for pixel, as they stand when built.
TEST(Appearance, EveryEngineDrawsTheSameBytesForTheSameScene) {
  Randomized& r = randomized();
  for (std::uint64_t seed : {31u, 32u}) {
    std::string rm, rb;
    const std::vector<Image> mujoco = images_of(r, seed, "mujoco", &rm), bullet = images_of(r, seed, "bullet", &rb);
    EXPECT_EQ(rm, rb);
    for (size_t k = 0; k < mujoco.size(); ++k) EXPECT_EQ(mujoco[k].pixels, bullet[k].pixels) << "seed " << seed << " camera " << k;
  }
}

template <class T>
std::vector<T> read_all(const H5::DataSet& d, const H5::PredType& type, std::vector<hsize_t>& dims) {
  const H5::DataSpace space = d.getSpace();
  dims.resize(static_cast<size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  hsize_t n = 1;
  for (hsize_t v : dims) n *= v;
  std::vector<T> out(n);
  d.read(out.data(), type);
  return out;
}

// A recorded episode's cameras, read back from its HDF5 file, put a marker at a known 3D point on
// the pixel where the renderer draws it for that episode's (jittered) exterior camera.
TEST(Appearance, StoredCamerasProjectAPointToWhereItIsDrawn) {
  Randomized& r = randomized();
  const auto plugins = make_plugin_set(r.config, r.registry);
  EpisodeRunner runner(r.factory, episode_options(r.config.require("episode").extras));
  EpisodeResult ep;
  std::uint64_t seed = 1;
  for (; seed < 15 && !ep.accepted; ++seed) {
    EpisodePlugins e = plugins->episode_plugins(0);  // success
    ep = runner.run(seed, "success", e);
  }
  --seed;
  ASSERT_TRUE(ep.accepted) << "no accepted success episode in seeds 1..14";
  const fs::path dir = fs::temp_directory_path() / ("dr_appearance_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "data_0.hdf5").string();
  {
    Hdf5ShardWriter w(file, env_args_json("test", "mujoco", 20));
    w.write(0, ep, "test");
  }
  H5::H5File f(file, H5F_ACC_RDONLY);
  std::vector<hsize_t> kd, ed;
  const std::vector<double> K = read_all<double>(f.openDataSet("data/demo_0/cameras/exterior/intrinsics"),
                                                 H5::PredType::NATIVE_DOUBLE, kd);
  const std::vector<double> E = read_all<double>(f.openDataSet("data/demo_0/cameras/exterior/extrinsics"),
                                                 H5::PredType::NATIVE_DOUBLE, ed);
  ASSERT_EQ(kd, (std::vector<hsize_t>{3, 3}));
  ASSERT_EQ(ed, (std::vector<hsize_t>{ep.record.frames.size(), 4, 4}));
  std::vector<hsize_t> wd;
  const std::vector<double> W = read_all<double>(f.openDataSet("data/demo_0/cameras/wrist/extrinsics"),
                                                 H5::PredType::NATIVE_DOUBLE, wd);
  EXPECT_NE(std::vector<double>(W.begin(), W.begin() + 16), std::vector<double>(W.end() - 16, W.end()))
      << "the wrist camera moves with the hand, frame by frame";
  {
    H5::Attribute a = f.openGroup("data/demo_0").openAttribute("appearance");
    std::string text;
    a.read(a.getStrType(), text);
    EXPECT_EQ(text, ep.scene.appearance);
  }
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = E[static_cast<size_t>(i)];
  Pose world_from_camera;
  world_from_camera.matrix() = M;

  // The episode's world again (same seed, same draw) with a white marker ball at P.
  SceneInstance scene;
  WorldSpec world = r.factory.make(seed, scene);
  const Vec3 P(0.7, -0.1, 0.3);  // in the air between the camera and the table: nothing hides it
  BodySpec marker;
  marker.name = "marker";
  marker.pose.translation() = P;
  Geometry ball;
  ball.type = Geometry::Type::kSphere;
  ball.size = Vec3(0.03, 0, 0);
  ball.rgba = {1, 1, 1, 1};
  marker.geoms.push_back(ball);
  world.bodies.push_back(marker);
  // The marker's own pixels only: a light of this draw may cast its shadow onto the table.
  for (LightSpec& l : world.lights) l.cast_shadow = false;
  auto engine = r.make<PhysicsBackend>("physics");
  ASSERT_TRUE(engine->build(world).is_ok());
  std::vector<Pose> links, bodies;
  engine->poses(links, bodies);
  auto renderer = r.make<Renderer>("renderer");
  ASSERT_TRUE(renderer->build(world, scene.cameras).is_ok());
  Image with, without;
  ASSERT_TRUE(renderer->render(links, bodies, 0, with, nullptr).is_ok());
  std::vector<Pose> hidden = bodies;
  hidden.back().translation() += Vec3(0, 0, -20);
  ASSERT_TRUE(renderer->render(links, hidden, 0, without, nullptr).is_ok());
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const size_t i = (static_cast<size_t>(y) * with.width + x) * 3;
      if (with.pixels[i] != without.pixels[i] || with.pixels[i + 1] != without.pixels[i + 1] ||
          with.pixels[i + 2] != without.pixels[i + 2]) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  ASSERT_GT(n, 12) << "the marker is not in view";
  const Vec3 c = world_from_camera.inverse() * P;
  const double u = K[0] * c.x() / c.z() + K[2], v = K[4] * c.y() / c.z() + K[5];
  EXPECT_NEAR(sx / n, u, 1.0);
  EXPECT_NEAR(sy / n, v, 1.0);
  fs::remove_all(dir);
}

TEST(Appearance, AnObjectTheJitteredCameraCannotSeeRejectsTheEpisode) {
  Randomized r({"appearance.camera_target_jitter=1.0", "appearance.camera_fovy_jitter=0", "cameras.0.fovy=8"});
  const auto plugins = make_plugin_set(r.config, r.registry);
  EpisodeRunner runner(r.factory, episode_options(r.config.require("episode").extras));
  int out_of_view = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    EpisodePlugins e = plugins->episode_plugins(0);
    const EpisodeResult ep = runner.run(seed, "success", e);
    if (ep.reject_reason == "object out of view") {
      ++out_of_view;
      EXPECT_FALSE(ep.accepted);
      EXPECT_NE(ep.reject_detail.find("camera exterior"), std::string::npos) << ep.reject_detail;
      EXPECT_TRUE(ep.images.empty() || ep.images[0].empty()) << "nothing is rendered for the dataset";
    }
  }
  EXPECT_GE(out_of_view, 3) << "an 8-degree camera aimed up to a metre off the table sees the object in most seeds?";
}

// Every object builds and, in the scenes of three seeds with the arm held at home for a second,
// stays where the sampler put it: on Bullet always. On MuJoCo 2.2 some box-shaped objects (butter,
// hammer, T-block, tea box, toothpaste) are launched or fault ("bad accelerations") within the
// first milliseconds of some placements, on the same scenes Bullet settles; the generator rejects
// those attempts (plausibility checks) and takes the next seed. So on MuJoCo every object must
// rest in at least one of the three scenes, and the others are listed.
void expect_objects_rest(const std::string& engine_name, int min_rested) {
  auto& pl = testing::pipeline();
  const std::vector<std::string> names = pl.factory.library().object_names();
  EXPECT_GE(names.size(), 60u);
  int unsettled = 0;
  for (const std::string& name : names) {
    int rested = 0;
    for (std::uint64_t seed : {5u, 6u, 7u}) {
      auto engine = pl.physics(engine_name);
      SceneInstance scene;
      const WorldSpec world = pl.factory.make_for(seed, name, "plate", scene);
      const Status built = engine->build(world);
      ASSERT_TRUE(built.is_ok()) << name << ": " << built.message();
      const int obj = testing::body_index(world, "object");
      std::vector<Pose> links, bodies;
      engine->poses(links, bodies);
      const Vec3 start = bodies[static_cast<size_t>(obj)].translation();
      Status stepped = Status::ok();
      for (int t = 0; t < 100 && stepped; ++t) {
        engine->set_joint_targets(world.robot.home, VecX::Zero(world.robot.home.size()));
        engine->set_gripper(pl.factory.kinematics().max_opening(), 10.0);
        stepped = engine->step(pl.factory.steps_per_control());
      }
      Vec3 end = start;
      if (stepped) {
        engine->poses(links, bodies);
        end = bodies[static_cast<size_t>(obj)].translation();
      }
      const bool rests = stepped && std::abs(end.z() - start.z()) < 0.01 && (end - start).head<2>().norm() < 0.05;
      if (rests) {
        ++rested;
      } else {
        ++unsettled;
        std::cout << "[ note     ] " << engine_name << ", " << name << ", seed " << seed << ": "
                  << (stepped ? "moved by " + std::to_string((end - start).norm()) + " m" : stepped.message()) << "\n";
      }
    }
    EXPECT_GE(rested, min_rested) << name << " rests in " << rested << " of 3 scenes on " << engine_name;
  }
  std::cout << "[ note     ] " << engine_name << ": " << unsettled << " of " << 3 * names.size()
            << " scenes did not settle\n";
}

TEST(ObjectLibrary, EveryShippedObjectLoadsAndRestsOnTheTable) {
  expect_objects_rest("bullet", 3);
  expect_objects_rest("mujoco", 1);
}

}  // namespace
}  // namespace densereward
