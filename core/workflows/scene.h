// The scene workflow (`densereward scene render`): one sampled scene of a config, after 0.2 s of
// settling on the table so the picture is a physical state, drawn by every camera: OUT/NAME_rgb.png,
// OUT/NAME_depth.png (16-bit, millimetres) and OUT/scene.json (the instruction, the object and
// container, the appearance drawn, each camera's intrinsics and pose, each body's pose).
//
// A config without cameras is refused (ConfigError naming the file); an engine or renderer that
// fails, or an output that cannot be written, is a RunError naming what failed.
#pragma once

#include <cstdint>
#include <string>

#include "core/workflows/context.h"

namespace densereward {

struct SceneRender {
  std::string instruction;
  int cameras = 0;
};

SceneRender render_scene(Context& ctx, const std::string& file, std::uint64_t seed, const std::string& out_dir);

}  // namespace densereward
