// The appearance: section's checks and draw, without a renderer: bad ranges and texture files are
// refused naming the key and the file; the default draw leaves a plain scene exactly as it was;
// a draw is the seed's and stays within its ranges.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include "core/common/errors.h"
#include "core/common/json.h"
#include "core/config/param_values.h"
#include "core/scene/appearance.h"
#include "core/scene/scene_sampler.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

// The section's defaults with `set` applied.
Params section(const std::map<std::string, ParamValue>& set = {}) {
  Params p;
  for (const ParamSpec& s : appearance_params()) {
    ParamValue v;
    std::string why;
    default_param_value(s, v, why);
    p.set(s.name, v);
  }
  for (const auto& [k, v] : set) p.set(k, v);
  return p;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

SceneInstance plain_scene() {
  SceneInstance s;
  BodySpec table;
  table.name = "table";
  table.role = BodySpec::Role::kTable;
  Geometry g;
  g.rgba = {0.62f, 0.48f, 0.34f, 1.0f};
  table.geoms.push_back(g);
  s.bodies.push_back(table);
  BodySpec object;
  object.name = "object";
  object.role = BodySpec::Role::kObject;
  object.geoms.push_back(g);
  s.bodies.push_back(object);
  return s;
}

std::vector<CameraSpec> cameras() {
  CameraSpec exterior;
  exterior.name = "exterior";
  CameraSpec wrist;
  wrist.name = "wrist";
  wrist.mount = "panda_hand";
  return {exterior, wrist};
}

TEST(AppearanceOptions, ARangeGivenHighToLowIsRefusedNamingItsKey) {
  const std::string msg = error_of([] { appearance_options(section({{"specular", std::vector<double>{0.9, 0.1}}})); });
  EXPECT_NE(msg.find("appearance.specular"), std::string::npos) << msg;
  EXPECT_NE(msg.find("high to low"), std::string::npos) << msg;
  EXPECT_NE(error_of([] { appearance_options(section({{"lights", std::vector<double>{1.5, 2}}})); }).find("appearance.lights"),
            std::string::npos);
  EXPECT_NE(error_of([] { appearance_options(section({{"reflectance", std::vector<double>{0.1}}})); }).find("2 numbers"),
            std::string::npos);
}

TEST(AppearanceOptions, AMissingOrUndecodableTextureIsRefusedNamingKeyAndFile) {
  const fs::path dir = fs::temp_directory_path() / ("dr_textures_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "broken.png") << "not a PNG at all";
  AppearanceOptions o = appearance_options(section({{"table_textures", std::vector<std::string>{"wood.png"}}}));
  std::string msg = error_of([&] { TextureSet(o, dir.string()); });
  EXPECT_NE(msg.find("appearance.table_textures"), std::string::npos) << msg;
  EXPECT_NE(msg.find((dir / "wood.png").string()), std::string::npos) << msg;
  o = appearance_options(section({{"object_textures", std::vector<std::string>{"checker", "broken.png"}}}));
  msg = error_of([&] { TextureSet(o, dir.string()); });
  EXPECT_NE(msg.find("appearance.object_textures: cannot decode the image"), std::string::npos) << msg;
  EXPECT_NE(msg.find("broken.png"), std::string::npos) << msg;
  fs::remove_all(dir);
  // The shipped textures load.
  o = appearance_options(section({{"table_textures", std::vector<std::string>{"textures/wood_light.png", "noise"}}}));
  const TextureSet shipped(o, std::string(DR_SOURCE_DIR) + "/configs");
  ASSERT_NE(shipped.image("textures/wood_light.png"), nullptr);
  EXPECT_EQ(shipped.image("textures/wood_light.png")->width, 128);
  EXPECT_EQ(shipped.image("noise"), nullptr);
}

TEST(AppearanceOptions, TheDefaultDrawLeavesAPlainSceneAsItWas) {
  SceneInstance s = plain_scene();
  apply_appearance(appearance_options(section()), TextureSet(), cameras(), 7, s);
  for (const BodySpec& b : s.bodies) {
    EXPECT_TRUE(b.geoms[0].material.is_default()) << b.name;
    EXPECT_EQ(b.geoms[0].rgba, Eigen::Vector4f(0.62f, 0.48f, 0.34f, 1.0f)) << b.name;
  }
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].position, Vec3(0.6, -0.4, 1.6));
  EXPECT_FALSE(s.lights[0].cast_shadow);
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].position, CameraSpec{}.position);
  EXPECT_EQ(s.cameras[0].fovy_deg, CameraSpec{}.fovy_deg);
  EXPECT_TRUE(s.robot_rgb_offset.isZero());
}

// The target object recoloured (the colour-cue test): its geoms take the colour, nothing else does,
// and a colour that is not 4 numbers is refused naming the key (a number outside [0, 1] is the
// config schema's: "expected list of numbers each in [0, 1]").
TEST(AppearanceOptions, TheObjectRgbaRecoloursTheTargetOnly) {
  SceneInstance s = plain_scene();
  const std::vector<double> red{0.85, 0.15, 0.1, 1.0};
  apply_appearance(appearance_options(section({{"object_rgba", red}})), TextureSet(), cameras(), 7, s);
  EXPECT_EQ(s.bodies[1].geoms[0].rgba, Eigen::Vector4f(0.85f, 0.15f, 0.1f, 1.0f));
  EXPECT_EQ(s.bodies[0].geoms[0].rgba, Eigen::Vector4f(0.62f, 0.48f, 0.34f, 1.0f)) << "the table keeps its colour";
  std::string msg = error_of([] { appearance_options(section({{"object_rgba", std::vector<double>{0.9, 0.1, 0.1}}})); });
  EXPECT_NE(msg.find("appearance.object_rgba: a colour is 4 numbers"), std::string::npos) << msg;
  // With jitter the recoloured object is jittered like the rest; the draw is the same as without it.
  SceneInstance a = plain_scene(), b = plain_scene();
  apply_appearance(appearance_options(section({{"color_jitter", 0.1}})), TextureSet(), cameras(), 7, a);
  apply_appearance(appearance_options(section({{"color_jitter", 0.1}, {"object_rgba", red}})), TextureSet(), cameras(), 7, b);
  EXPECT_EQ(a.bodies[0].geoms[0].rgba, b.bodies[0].geoms[0].rgba) << "recolouring draws nothing";
  EXPECT_NEAR(b.bodies[1].geoms[0].rgba[0] - 0.85f, a.bodies[1].geoms[0].rgba[0] - 0.62f, 1e-6);
}

TEST(AppearanceOptions, ADrawIsTheSeedsAndStaysWithinItsRanges) {
  const AppearanceOptions o = appearance_options(section({{"table_textures", std::vector<std::string>{"checker", "gradient"}},
                                                          {"specular", std::vector<double>{0.2, 0.3}},
                                                          {"lights", std::vector<double>{2, 3}},
                                                          {"camera_position_jitter", 0.05},
                                                          {"camera_fovy_jitter", 3.0}}));
  std::set<std::string> records;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SceneInstance a = plain_scene(), b = plain_scene();
    apply_appearance(o, TextureSet(), cameras(), seed, a);
    apply_appearance(o, TextureSet(), cameras(), seed, b);
    EXPECT_EQ(a.appearance, b.appearance);
    records.insert(a.appearance);
    const Material& table = a.bodies[0].geoms[0].material;
    EXPECT_TRUE(table.texture.kind == Texture::Kind::kChecker || table.texture.kind == Texture::Kind::kGradient);
    EXPECT_GE(table.specular, 0.2f);
    EXPECT_LE(table.specular, 0.3f);
    EXPECT_GE(a.lights.size(), 2u);
    EXPECT_LE(a.lights.size(), 3u);
    EXPECT_LE((a.cameras[0].position - CameraSpec{}.position).cwiseAbs().maxCoeff(), 0.05);
    EXPECT_LE(std::abs(a.cameras[0].fovy_deg - CameraSpec{}.fovy_deg), 3.0);
    EXPECT_EQ(a.cameras[1].position, CameraSpec{}.position) << "a camera on the robot is not jittered";
    const Json rec = Json::parse(a.appearance);
    EXPECT_EQ(rec["bodies"][0]["texture"]["name"], table.texture.name);
  }
  EXPECT_GE(records.size(), 19u) << "twenty seeds draw (nearly) twenty appearances";
}

}  // namespace
}  // namespace densereward
