#include "core/workflows/scene.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/image_file.h"
#include "core/common/json.h"
#include "core/config/pipeline_config.h"
#include "core/plugin_loader/plugin_registry.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

Json pose_json(const Pose& p) {
  const Quat q(p.linear());
  return Json{{"position", {p.translation().x(), p.translation().y(), p.translation().z()}},
              {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

// One camera's RGB and depth (in whole millimetres, clamped to 16 bits) as PNG files.
void write_camera(const fs::path& out, const std::string& name, Image& rgb, const DepthImage& depth) {
  cv::Mat rgb_mat(rgb.height, rgb.width, CV_8UC3, rgb.pixels.data());
  cv::Mat bgr;
  cv::cvtColor(rgb_mat, bgr, cv::COLOR_RGB2BGR);
  write_image((out / (name + "_rgb.png")).string(), bgr);
  cv::Mat mm(depth.height, depth.width, CV_16UC1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const double m = depth.metres[static_cast<size_t>(y) * depth.width + x] * 1000.0;
      mm.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::clamp(m, 0.0, 65535.0));
    }
  write_image((out / (name + "_depth.png")).string(), mm);
}

}  // namespace

SceneRender render_scene(Context& ctx, const std::string& file, std::uint64_t seed, const std::string& out_dir) {
  PipelineConfig cfg = ctx.load(file);
  PluginRegistry& registry = ctx.registry();
  const ConfigBlock& physics_block = cfg.require("physics");
  const ConfigBlock& renderer_block = cfg.require("renderer");
  WorldFactory factory(cfg.world());
  if (factory.cameras().empty()) throw ConfigError(file + ": 'cameras' lists no camera to render");

  SceneInstance scene;
  const WorldSpec world = factory.make(seed, scene);
  auto physics = registry.create<PhysicsBackend>(*physics_block.factory, physics_block.params);
  if (Status s = physics->build(world); !s) throw RunError(s.message());
  if (Status s = physics->step(static_cast<int>(0.2 / factory.timestep())); !s) throw RunError(s.message());
  auto renderer = registry.create<Renderer>(*renderer_block.factory, renderer_block.params);
  if (Status s = renderer->build(world, scene.cameras); !s) throw RunError(s.message());

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw RunError("cannot create output directory '" + out_dir + "': " + ec.message());

  std::vector<Pose> links, bodies;
  physics->poses(links, bodies);
  Json json{{"config", file},
            {"seed", seed},
            {"instruction", scene.instruction},
            {"object", scene.target_kind},
            {"container", scene.container_kind},
            {"appearance", Json::parse(scene.appearance)},
            {"cameras", Json::array()},
            {"bodies", Json::object()}};
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const int camera = static_cast<int>(c);
    Image rgb;
    DepthImage depth;
    if (Status s = renderer->render(links, bodies, camera, rgb, &depth); !s) throw RunError(s.message());
    write_camera(out_dir, scene.cameras[c].name, rgb, depth);
    const CameraIntrinsics k = renderer->intrinsics(camera);
    json["cameras"].push_back(Json{{"name", scene.cameras[c].name},
                                   {"width", k.width},
                                   {"height", k.height},
                                   {"fx", k.fx},
                                   {"fy", k.fy},
                                   {"cx", k.cx},
                                   {"cy", k.cy},
                                   {"depth_unit", "mm"},
                                   {"pose", pose_json(renderer->camera_pose(camera))}});
  }
  for (size_t b = 0; b < world.bodies.size(); ++b) json["bodies"][world.bodies[b].name] = pose_json(bodies[b]);
  write_file_atomic((fs::path(out_dir) / "scene.json").string(), json_text(json, 2) + "\n");
  return {scene.instruction, static_cast<int>(scene.cameras.size())};
}

}  // namespace densereward
