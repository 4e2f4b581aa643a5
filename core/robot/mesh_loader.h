// Reads triangle meshes (OBJ, STL, PLY, DAE, ... anything assimp reads) into the SDK's
// TriangleMesh, with all sub-meshes merged and node transforms applied.
#pragma once

#include <memory>
#include <string>

#include "densereward/world.h"

namespace densereward {

// Throws ConfigError naming the file (and `context`, e.g. "link panda_hand") when the file is
// missing, unreadable, or has no triangles.
std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Vec3& scale,
                                              const std::string& context);

}  // namespace densereward
