// Reads triangle meshes (OBJ, STL, PLY, DAE, ... anything assimp reads) into the SDK's
// TriangleMesh, with all sub-meshes merged and node transforms applied.
#pragma once

#include <memory>
#include <string>

#include "densereward/world.h"

namespace densereward {

// Throws ConfigError naming the file (and `context`, e.g. "link panda_hand") when the file is
// missing, unreadable, or has no triangles.
// Faces wound inwards (common in downloaded assets) are turned outwards on loading: for a closed
// mesh whose enclosed volume comes out negative, every face's winding is reversed. True when it
// reversed them; an open mesh is left as it is.
std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Vec3& scale,
                                              const std::string& context);
bool turn_faces_outward(TriangleMesh& mesh);

}  // namespace densereward
