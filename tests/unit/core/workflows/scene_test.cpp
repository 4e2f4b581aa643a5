// The scene workflow (core/workflows/scene.h): every camera's RGB and depth of a sampled scene
// read back (the depth in millimetres, where the table lies), scene.json naming the scene and every
// body; a config without cameras and an output path that is a file are refused with what is wrong.
#include "core/workflows/scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/common/errors.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

const std::string kDefault = std::string(DR_SOURCE_DIR) + "/configs/default.yaml";

TEST(SceneRender, EveryCameraAndTheSceneAreWritten) {
  const std::string out = ::testing::TempDir() + "scene_render_all";
  fs::remove_all(out);
  Context ctx({DR_PLUGIN_DIR}, {});
  const SceneRender r = render_scene(ctx, kDefault, 3, out);
  EXPECT_FALSE(r.instruction.empty());
  ASSERT_EQ(r.cameras, 2);
  std::ifstream in(out + "/scene.json");
  const nlohmann::json scene = nlohmann::json::parse(in);
  EXPECT_EQ(scene["instruction"], r.instruction);
  EXPECT_EQ(scene["seed"], 3);
  ASSERT_EQ(scene["cameras"].size(), 2u);
  EXPECT_TRUE(scene["bodies"].contains("table"));
  for (const auto& cam : scene["cameras"]) {
    const std::string name = cam["name"];
    const cv::Mat rgb = cv::imread(out + "/" + name + "_rgb.png", cv::IMREAD_UNCHANGED);
    const cv::Mat depth = cv::imread(out + "/" + name + "_depth.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(rgb.empty()) << name;
    ASSERT_FALSE(depth.empty()) << name;
    EXPECT_EQ(rgb.type(), CV_8UC3);
    EXPECT_EQ(depth.type(), CV_16UC1);
    EXPECT_EQ(rgb.cols, cam["width"].get<int>());
    // The centre pixel looks at something within 5 cm and 3 m of the camera.
    const int mm = depth.at<std::uint16_t>(depth.rows / 2, depth.cols / 2);
    EXPECT_GT(mm, 50) << name;
    EXPECT_LT(mm, 3000) << name;
  }
}

TEST(SceneRender, BadInputIsNamed) {
  Context ctx({DR_PLUGIN_DIR}, {"cameras=[]"});
  try {
    (void)render_scene(ctx, kDefault, 1, ::testing::TempDir() + "scene_render_none");
    ADD_FAILURE() << "a config without cameras was rendered";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'cameras'"), std::string::npos) << e.what();
  }
  const std::string file = ::testing::TempDir() + "scene_render_is_a_file";
  std::ofstream(file) << "x";
  Context plain({DR_PLUGIN_DIR}, {});
  try {
    (void)render_scene(plain, kDefault, 1, file);
    ADD_FAILURE() << "a file was taken for the output directory";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
