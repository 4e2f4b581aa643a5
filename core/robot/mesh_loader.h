// Reads triangle meshes (OBJ, STL, PLY, DAE, ... anything assimp reads) into the SDK's
// TriangleMesh, with all sub-meshes merged and node transforms applied.
#pragma once

#include <memory>
#include <string>

#include "densereward/world.h"

namespace densereward {

// Throws ConfigError naming the file (and `context`, e.g. "link panda_hand") when the file is
// missing, unreadable, or has no triangles.
// Faces are wound consistently and outwards on loading (see orient_faces).
std::shared_ptr<const TriangleMesh> load_mesh(const std::string& path, const Vec3& scale,
                                              const std::string& context);

// Downloaded assets often have faces wound inwards, or some faces wound against their neighbours
// (parts stitched together). Each connected part is wound consistently (across every edge that two
// faces share, they run it opposite ways), each closed part outwards (positive enclosed volume);
// an open part keeps the winding of its first face. Faces that still run an edge a second time the
// same way (three or more faces at one edge) are dropped.
struct FaceOrientation {
  int turned = 0;   // faces whose winding was reversed
  int dropped = 0;  // faces removed at non-manifold edges
};
FaceOrientation orient_faces(TriangleMesh& mesh);

// True for a file that says it was modelled Y-up: glTF (so by its specification) and Collada with
// <up_axis>Y_UP</up_axis>. Vertices are read as written (a Collada up axis is not applied), so such
// an object lies on its side on the table until it is turned (the object library warns).
bool declared_y_up(const std::string& path);

}  // namespace densereward
