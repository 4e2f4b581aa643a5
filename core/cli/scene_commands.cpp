// `densereward scene render`: the scene workflow (core/workflows/scene.h), its result printed.
#include <iostream>

#include "core/cli/commands.h"
#include "core/workflows/scene.h"

namespace densereward::cli {

int scene_render(Context& ctx, const std::string& file, std::uint64_t seed, const std::string& out_dir) {
  const SceneRender r = render_scene(ctx, file, seed, out_dir);
  std::cout << "instruction: " << r.instruction << "\n"
            << "wrote " << r.cameras << " camera(s) (RGB + depth in mm) and scene.json to " << out_dir << "\n";
  return 0;
}

}  // namespace densereward::cli
