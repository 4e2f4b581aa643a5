#include "core/scene/object_library.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/common/errors.h"
#include "core/common/yaml_location.h"
#include "core/robot/mesh_loader.h"
#include "core/robot/robot_loader.h"
#include "densereward/number_text.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

struct Reader {
  std::string file;
  fs::path dir;
  std::vector<std::string>* warnings;  // what loading judged and worked around

  [[noreturn]] void fail(const YAML::Node& n, const std::string& msg) const {
    throw ConfigError(yaml_location(file, n) + msg);
  }
  double number(const YAML::Node& n, const std::string& key, double min) const {
    if (!n[key]) fail(n, "missing '" + key + "'");
    try {
      const double v = n[key].as<double>();
      if (!(v >= min)) fail(n[key], "'" + key + "' must be at least " + std::to_string(min));
      return v;
    } catch (const YAML::Exception&) {
      fail(n[key], "'" + key + "' must be a number");
    }
  }
  Vec3 vec(const YAML::Node& n, const std::string& key, const Vec3& def) const {
    if (!n[key]) return def;
    const YAML::Node v = n[key];
    if (!v.IsSequence() || v.size() != 3) fail(v, "'" + key + "' must be a list of 3 numbers");
    try {
      return Vec3(v[0].as<double>(), v[1].as<double>(), v[2].as<double>());
    } catch (const YAML::Exception&) {
      fail(v, "'" + key + "' must be a list of 3 numbers");
    }
  }
  Pose rotation(const YAML::Node& n) const {
    const Vec3 rpy = vec(n, "rpy", Vec3::Zero());
    Pose p = Pose::Identity();
    p.linear() = (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                  Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
                     .toRotationMatrix();
    return p;
  }
  Eigen::Vector4f rgba(const YAML::Node& n) const {
    if (!n["rgba"]) return {0.7f, 0.7f, 0.7f, 1.0f};
    const YAML::Node v = n["rgba"];
    if (!v.IsSequence() || v.size() != 4) fail(v, "'rgba' must be a list of 4 numbers in [0, 1]");
    Eigen::Vector4f c;
    for (int i = 0; i < 4; ++i) c[i] = v[i].as<float>();
    return c;
  }

  Geometry part(const YAML::Node& p, const std::string& owner) const {
    if (!p.IsMap()) fail(p, "a part must be a mapping with 'shape'");
    static const std::vector<std::string> keys{"shape", "size", "radius", "length", "file",
                                               "scale", "pos", "rpy", "rgba"};
    for (auto it = p.begin(); it != p.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (std::find(keys.begin(), keys.end(), k) == keys.end())
        fail(it->first, "unknown key '" + k + "' in a part of '" + owner +
                            "'; valid keys: shape, size, radius, length, file, scale, pos, rpy, rgba");
    }
    if (!p["shape"]) fail(p, "a part of '" + owner + "' needs 'shape'");
    const std::string shape = p["shape"].as<std::string>();
    Geometry g;
    g.name = owner;
    g.rgba = rgba(p);
    g.origin = rotation(p);
    g.origin.translation() = vec(p, "pos", Vec3::Zero());
    if (shape == "box") {
      g.type = Geometry::Type::kBox;
      g.size = vec(p, "size", Vec3::Zero());
      if (g.size.minCoeff() <= 0) fail(p, "a box of '" + owner + "' needs a positive 'size: [x, y, z]'");
    } else if (shape == "sphere") {
      g.type = Geometry::Type::kSphere;
      g.size = Vec3(number(p, "radius", 1e-4), 0, 0);
    } else if (shape == "cylinder" || shape == "capsule") {
      g.type = shape == "cylinder" ? Geometry::Type::kCylinder : Geometry::Type::kCapsule;
      g.size = Vec3(number(p, "radius", 1e-4), number(p, "length", 1e-4), 0);
    } else if (shape == "mesh") {
      if (!p["file"]) fail(p, "a mesh part of '" + owner + "' needs 'file'");
      const fs::path f = dir / p["file"].as<std::string>();
      g.type = Geometry::Type::kMesh;
      try {
        g.mesh = load_mesh(f.lexically_normal().string(), vec(p, "scale", Vec3::Ones()), "object '" + owner + "'");
      } catch (const ConfigError& e) {
        fail(p["file"], e.what());
      }
      if (!p["rpy"] && declared_y_up(f.string()))
        warnings->push_back(yaml_location(file, p["file"]) + "mesh '" + p["file"].as<std::string>() + "' of '" + owner +
                            "' was modelled Y-up; objects stand along +z, so it lies on its side: give the part "
                            "'rpy: [1.5708, 0, 0]' to stand it up");
    } else {
      fail(p["shape"], "unknown shape '" + shape + "' in '" + owner +
                           "'; shapes: box, sphere, cylinder, capsule, mesh");
    }
    return g;
  }
};

// Corners (or vertices) of a part in the body frame, for extents.
std::vector<Vec3> part_points(const Geometry& g) {
  std::vector<Vec3> local;
  if (g.type == Geometry::Type::kMesh) {
    for (const auto& v : g.mesh->vertices) local.push_back(v.cast<double>());
  } else {
    Vec3 half;
    switch (g.type) {
      case Geometry::Type::kBox: half = g.size / 2; break;
      case Geometry::Type::kSphere: half = Vec3::Constant(g.size.x()); break;
      case Geometry::Type::kCylinder: half = Vec3(g.size.x(), g.size.x(), g.size.y() / 2); break;
      default: half = Vec3(g.size.x(), g.size.x(), g.size.y() / 2 + g.size.x()); break;
    }
    for (int i = 0; i < 8; ++i)
      local.emplace_back(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(),
                         i & 4 ? half.z() : -half.z());
  }
  for (Vec3& p : local) p = g.origin * p;
  return local;
}

// Volume and inertia about the part's own centre, in its own frame. Meshes use their bounding box.
void part_mass_properties(const Geometry& g, double& volume, Eigen::Matrix3d& unit_inertia) {
  Vec3 e;  // box extents for box-like shapes
  switch (g.type) {
    case Geometry::Type::kSphere: {
      const double r = g.size.x();
      volume = 4.0 / 3.0 * M_PI * r * r * r;
      unit_inertia = Eigen::Matrix3d::Identity() * 0.4 * r * r;
      return;
    }
    case Geometry::Type::kCylinder:
    case Geometry::Type::kCapsule: {
      const double r = g.size.x(), h = g.size.y() + (g.type == Geometry::Type::kCapsule ? 2 * r : 0);
      volume = M_PI * r * r * h;
      const double ixy = (3 * r * r + h * h) / 12.0;
      unit_inertia = Eigen::Vector3d(ixy, ixy, 0.5 * r * r).asDiagonal();
      return;
    }
    case Geometry::Type::kMesh: {
      Eigen::AlignedBox3d box;
      for (const auto& v : g.mesh->vertices) box.extend(v.cast<double>());
      e = box.sizes();
      break;
    }
    default: e = g.size; break;
  }
  volume = e.prod();
  unit_inertia = Eigen::Vector3d(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                                 e.x() * e.x() + e.y() * e.y())
                     .asDiagonal();
  unit_inertia /= 12.0;
}

// The parts' extent in the body frame.
Eigen::AlignedBox3d parts_box(const std::vector<Geometry>& parts) {
  Eigen::AlignedBox3d box;
  for (const Geometry& g : parts)
    for (const Vec3& p : part_points(g)) box.extend(p);
  return box;
}

void finish(LibraryItem& item, double mass) {
  const Eigen::AlignedBox3d box = parts_box(item.parts);
  double total_volume = 0;
  Vec3 com = Vec3::Zero();
  std::vector<double> volumes;
  std::vector<Eigen::Matrix3d> inertias;
  for (const Geometry& g : item.parts) {
    double v;
    Eigen::Matrix3d I;
    part_mass_properties(g, v, I);
    Vec3 centre = g.origin.translation();
    if (g.type == Geometry::Type::kMesh) {
      Eigen::AlignedBox3d mb;
      for (const auto& p : g.mesh->vertices) mb.extend(p.cast<double>());
      centre = g.origin * mb.center();
    }
    volumes.push_back(v);
    inertias.push_back(I);
    com += v * centre;
    total_volume += v;
  }
  item.bottom = box.min().z();
  item.top = box.max().z();
  item.footprint = std::max({std::abs(box.min().x()), std::abs(box.max().x()),
                             std::abs(box.min().y()), std::abs(box.max().y())}) *
                   std::sqrt(2.0);
  item.width = std::min(box.sizes().x(), box.sizes().y());
  if (mass <= 0 || total_volume <= 0) return;
  com /= total_volume;
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < item.parts.size(); ++i) {
    const double m = mass * volumes[i] / total_volume;
    const Eigen::Matrix3d R = item.parts[i].origin.linear();
    const Vec3 r = item.parts[i].origin.translation() - com;
    I += m * R * inertias[i] * R.transpose() +
         m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
  }
  item.inertial.mass = mass;
  item.inertial.com = com;
  item.inertial.inertia = I;
}

// Why a declared inertial cannot belong to a rigid body of this collision extent, or "". Many
// downloaded URDFs carry placeholder inertias (pybullet_data's objects declare ixx = 1 kg m^2 for
// 0.1 kg bodies a few centimetres across; pybullet itself recomputes them from the shapes): the
// principal moments must be positive, obey the triangle inequality, and none can exceed
// mass x (the extent's diagonal)^2, since no point of the body lies farther than that from an axis
// through its centre of mass.
std::string implausible_inertia(const Inertial& in, const Eigen::AlignedBox3d& box) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(in.inertia);
  const Vec3 m = eig.eigenvalues();
  if (!(m.minCoeff() > 0)) return "a principal moment is not positive";
  if (m(0) + m(1) < m(2) * (1 - 1e-6)) return "its principal moments break the triangle inequality";
  const double bound = in.mass * box.sizes().squaredNorm();
  if (m.maxCoeff() > bound)
    return "a principal moment of " + number_text(m.maxCoeff(), 3) + " kg m^2 is more than " + number_text(in.mass, 3) +
           " kg can have within " + number_text(box.sizes().norm(), 3) + " m";
  if (!box.contains(in.com)) return "its centre of mass lies outside the collision geometry's extent";
  return "";
}

// An object or container given as `urdf: file` (relative to the library): its collision geometry is
// the item's parts, its visual geometry what is drawn, its mass and inertia the URDF's (`mass:` in
// the entry overrides the mass, scaling the inertia) unless they are implausible, in which case they
// come from the collision geometry like a primitive item's and a warning says so.
void read_urdf_item(const Reader& r, const YAML::Node& e, LibraryItem& item, bool container) {
  const fs::path file = (r.dir / e["urdf"].as<std::string>()).lexically_normal();
  UrdfBody body;
  try {
    body = load_urdf_body(file.string());
  } catch (const ConfigError& err) {
    r.fail(e["urdf"], err.what());
  }
  const Pose turn = r.rotation(e);
  for (Geometry& g : body.collisions) g.origin = turn * g.origin, g.name = item.name;
  for (Geometry& g : body.visuals) g.origin = turn * g.origin, g.name = item.name;
  item.parts = std::move(body.collisions);
  item.visuals = std::move(body.visuals);
  const double declared = body.inertial.mass;
  const double mass = container ? 0.0 : e["mass"] ? r.number(e, "mass", 1e-3) : declared;
  if (!container && !(mass > 0))
    r.fail(e["urdf"], "object URDF '" + file.string() + "' declares no mass; give the entry a 'mass' (kg)");
  finish(item, mass);  // extents, and the inertia of the collision geometry at uniform density
  if (container || !(declared > 0)) return;
  Inertial in = body.inertial;
  in.com = turn * in.com;
  in.inertia = turn.linear() * in.inertia * turn.linear().transpose() * (mass / declared);
  in.mass = mass;
  const std::string why = implausible_inertia(in, parts_box(item.parts));
  if (why.empty()) {
    item.inertial = in;
    return;
  }
  r.warnings->push_back(yaml_location(r.file, e["urdf"]) + "the inertia of '" + file.string() + "' is not that of a " +
                        number_text(mass, 3) + " kg body of its size (" + why + "); object '" + item.name +
                        "' uses the inertia of its collision geometry at uniform density");
}

std::map<std::string, LibraryItem> read_items(const Reader& r, const YAML::Node& root,
                                              const std::string& section, bool containers) {
  std::map<std::string, LibraryItem> out;
  const YAML::Node list = root[section];
  if (!list) return out;
  if (!list.IsMap()) r.fail(list, "'" + section + "' must be a mapping of names to entries");
  for (auto it = list.begin(); it != list.end(); ++it) {
    const std::string name = it->first.as<std::string>();
    const YAML::Node e = it->second;
    const bool urdf = e.IsMap() && e["urdf"];
    if (urdf && e["parts"]) r.fail(e, "'" + name + "' has both 'parts' and 'urdf'; give one");
    if (!urdf && (!e.IsMap() || !e["parts"] || !e["parts"].IsSequence() || e["parts"].size() == 0))
      r.fail(e, "'" + name + "' needs a non-empty 'parts' list or a 'urdf' file");
    for (auto k = e.begin(); k != e.end(); ++k) {
      const std::string key = k->first.as<std::string>();
      if (key != "parts" && key != "mass" && key != "display_name" && key != "preposition" &&
          !(urdf && (key == "urdf" || key == "rpy")))
        r.fail(k->first, "unknown key '" + key + "' in '" + name + "'; valid keys: " +
                             (urdf ? "urdf, rpy, mass, display_name, preposition" : "parts, mass, display_name, "
                                                                                    "preposition (or urdf, rpy)"));
    }
    LibraryItem item;
    item.name = name;
    item.display_name = e["display_name"] ? e["display_name"].as<std::string>() : name;
    std::replace(item.display_name.begin(), item.display_name.end(), '_', ' ');
    item.preposition = e["preposition"] ? e["preposition"].as<std::string>() : "in";
    if (urdf) {
      read_urdf_item(r, e, item, containers);
    } else {
      for (const YAML::Node& p : e["parts"]) item.parts.push_back(r.part(p, name));
      finish(item, containers ? 0.0 : r.number(e, "mass", 1e-3));
    }
    out.emplace(name, std::move(item));
  }
  return out;
}

}  // namespace

ObjectLibrary ObjectLibrary::load(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": object library does not exist or cannot be read (scene.object_library)");
  } catch (const YAML::ParserException& e) {
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    throw ConfigError(yaml_syntax_error(path, text, e));
  }
  ObjectLibrary lib;
  Reader r{path, fs::absolute(path).parent_path(), &lib.warnings_};
  lib.source_ = path;
  try {
    lib.objects_ = read_items(r, root, "objects", false);
    lib.containers_ = read_items(r, root, "containers", true);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (lib.objects_.empty()) throw ConfigError(path + ": the library has no 'objects'");
  if (lib.containers_.empty()) throw ConfigError(path + ": the library has no 'containers'");
  return lib;
}

namespace {
[[noreturn]] void unknown(const std::string& what, const std::string& name, const std::string& key,
                          const std::vector<std::string>& names, const std::string& source) {
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError(key + ": no " + what + " named '" + name + "' in " + source + "; available: " + list);
}
}  // namespace

const LibraryItem& ObjectLibrary::object(const std::string& name, const std::string& key) const {
  auto it = objects_.find(name);
  if (it == objects_.end()) unknown("object", name, key, object_names(), source_);
  return it->second;
}

const LibraryItem& ObjectLibrary::container(const std::string& name, const std::string& key) const {
  auto it = containers_.find(name);
  if (it == containers_.end()) unknown("container", name, key, container_names(), source_);
  return it->second;
}

std::vector<std::string> ObjectLibrary::object_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : objects_) out.push_back(k);
  return out;
}

std::vector<std::string> ObjectLibrary::container_names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : containers_) out.push_back(k);
  return out;
}

}  // namespace densereward
