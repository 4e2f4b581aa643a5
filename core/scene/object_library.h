// The object library: named graspable objects and goal containers, each a rigid body made of
// primitive parts and meshes, read from a YAML file (configs/objects/library.yaml).
//
//   objects:
//     mug:
//       mass: 0.3
//       parts:
//         - { shape: cylinder, radius: 0.038, length: 0.09, rgba: [0.2, 0.4, 0.8, 1] }
//         - { shape: box, size: [0.012, 0.02, 0.05], pos: [0.045, 0, 0] }
//   containers:
//     bowl: { preposition: in, parts: [...] }
//
// Shapes: box (size), sphere (radius), cylinder and capsule (radius, length, along local z),
// mesh (file relative to the library, optional scale: [x, y, z] per axis). pos / rpy place a part
// in the body frame. Objects stand on the table along +z: a mesh modelled Y-up (many exported from
// Blender, glTF, Collada) lies on its side until its part is given `rpy: [1.5708, 0, 0]`.
// An entry may instead be a URDF file (one rigid link, or links joined by fixed joints):
//     duck: { urdf: ../assets/duck_vhacd.urdf, rpy: [1.5708, 0, 0], mass: 0.1 }
// Its collision geometry is what the engines simulate, its visual geometry what is drawn, its mass
// and inertia the URDF's (`mass` overrides the mass); an inertia no body of that size can have
// (placeholders are common) is replaced by the collision geometry's, with a warning. `rpy` turns
// the whole body; the URDF's mesh `scale` applies.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "densereward/world.h"

namespace densereward {

struct LibraryItem {
  std::string name;
  std::string display_name;   // for instructions: "soup can"
  std::string preposition;    // containers: "in" or "on"
  std::vector<Geometry> parts;    // collision geometry (and what is drawn when `visuals` is empty)
  std::vector<Geometry> visuals;  // what is drawn, when it differs (a URDF item's visual geometry)
  Inertial inertial;          // from the parts' volumes at uniform density, scaled to `mass`
  double bottom = 0.0;        // lowest z of the parts in the body frame (resting offset)
  double top = 0.0;           // highest z
  double footprint = 0.0;     // radius of the parts' extent in the xy plane
  double width = 0.0;         // smallest horizontal extent (what a gripper must span)
};

class ObjectLibrary {
 public:
  // Throws ConfigError naming file:line for bad entries and missing meshes.
  static ObjectLibrary load(const std::string& path);

  [[nodiscard]] const LibraryItem& object(const std::string& name, const std::string& key) const;
  [[nodiscard]] const LibraryItem& container(const std::string& name, const std::string& key) const;
  [[nodiscard]] std::vector<std::string> object_names() const;
  [[nodiscard]] std::vector<std::string> container_names() const;
  [[nodiscard]] const std::string& source() const { return source_; }
  // What loading judged and worked around, file:line first (the commands print them).
  [[nodiscard]] const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::string source_;
  std::vector<std::string> warnings_;
  std::map<std::string, LibraryItem> objects_, containers_;
};

}  // namespace densereward
