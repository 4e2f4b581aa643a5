// Shared by the MuJoCo physics plugin and the MuJoCo renderer plugin (plugin-side code, SDK only):
// writes MJCF text for WorldSpec geometry, compiles MJCF text into an mjModel without touching
// the file system, and installs MuJoCo error handlers that never wait on stdin or exit.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "densereward/status.h"
#include "densereward/world.h"

namespace densereward::mjcf {

// Collects <mesh> assets while geoms are written.
class MeshAssets {
 public:
  // Returns the asset name for this mesh (registering it the first time).
  std::string add(const TriangleMesh& mesh);
  [[nodiscard]] std::string xml() const { return assets_.str(); }

 private:
  std::vector<const TriangleMesh*> meshes_;
  std::ostringstream assets_;
};

// Collects <texture> and <material> assets while geoms are written (the renderer's; physics
// models carry no materials). MJCF has no way to give a texture's texels inline, so an image
// texture is declared as a flat builtin of the image's size and its texels are copied into the
// compiled model (fill_images) before the renderer uploads it.
class MaterialAssets {
 public:
  // Returns the material name for `m` on a geom of `type` (boxes and planes get 2D textures
  // projected from above, other shapes a cube texture shrink-wrapped around them).
  std::string add(const Material& m, Geometry::Type type);
  [[nodiscard]] std::string xml() const { return assets_.str(); }
  // Copies every image texture's texels into `m` (compiled from xml()).
  void fill_images(mjModel* m) const;

 private:
  struct ImageTexture {
    std::string name;
    std::shared_ptr<const Image> image;
    bool cube = false;
    int size = 0;  // cube: the side of each face
  };
  std::string image_texture(const std::shared_ptr<const Image>& image, bool cube);
  std::vector<ImageTexture> images_;
  std::ostringstream assets_;
  int textures_ = 0, materials_ = 0;
};

std::string vec_text(const Vec3& v);
std::string pose_attrs(const Pose& p);  // pos="..." quat="..."
std::string rgba_text(const Eigen::Vector4f& c);

// A <geom .../> element for `g` with extra attributes (contype, friction, ...). `name` may be
// empty. Planes become a large thin box so that every engine agrees on the table's extent.
// With `materials`, a geom whose material is not the default one gets it.
std::string geom_xml(const Geometry& g, const std::string& name, const std::string& extra,
                     MeshAssets& assets, MaterialAssets* materials = nullptr);

// An <inertial .../> element: the inertia tensor is diagonalised (principal axes in quat) and
// nudged to satisfy the triangle inequality MuJoCo checks. Empty when mass is zero.
std::string inertial_xml(const Inertial& in);

// Compiles MJCF text. Errors come back as a Status with MuJoCo's message.
Result<mjModel*> compile(const std::string& xml);

// Installs handlers for mju_user_error / mju_user_warning (once per process): errors throw
// std::runtime_error instead of waiting for Enter and exiting; warnings are kept for
// last_warning().
void install_error_handlers();
std::string last_warning();

}  // namespace densereward::mjcf
