#include "core/scene/scene_sampler.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/common/errors.h"

namespace densereward {
namespace {

// A different stream per purpose, all from the episode seed (splitmix64 of seed and tag).
std::uint64_t mix(std::uint64_t seed, std::uint64_t tag) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (tag + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

Pose planar_pose(double x, double y, double z, double yaw) {
  Pose p = Pose::Identity();
  p.translation() = Vec3(x, y, z);
  p.linear() = Eigen::AngleAxisd(yaw, Vec3::UnitZ()).toRotationMatrix();
  return p;
}

BodySpec box_body(const std::string& name, BodySpec::Role role, const Vec3& size, const Vec3& centre,
                  const Eigen::Vector4f& rgba) {
  BodySpec b;
  b.name = name;
  b.role = role;
  b.pose = planar_pose(centre.x(), centre.y(), centre.z(), 0);
  Geometry g;
  g.type = Geometry::Type::kBox;
  g.size = size;
  g.rgba = rgba;
  g.name = name;
  b.geoms.push_back(g);
  return b;
}

BodySpec item_body(const LibraryItem& item, const std::string& name, BodySpec::Role role,
                   bool dynamic, const Pose& pose) {
  BodySpec b;
  b.name = name;
  b.role = role;
  b.dynamic = dynamic;
  b.pose = pose;
  b.inertial = item.inertial;
  b.geoms = item.parts;
  b.visuals = item.visuals;
  for (Geometry& g : b.geoms) g.name = name;
  for (Geometry& g : b.visuals) g.name = name;
  return b;
}

std::string fill(std::string text, const std::string& key, const std::string& value) {
  for (size_t pos = text.find(key); pos != std::string::npos; pos = text.find(key, pos + value.size()))
    text.replace(pos, key.size(), value);
  return text;
}

// Top-down TCP pose (approach along -z) above a point, turned by yaw.
Pose top_down(const Vec3& p, double yaw) {
  Pose t = Pose::Identity();
  t.translation() = p;
  t.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(M_PI, Vec3::UnitX()))
                   .toRotationMatrix();
  return t;
}

}  // namespace

const OptionTable<SceneOptions>& scene_table() {
  using O = SceneOptions;
  static const OptionTable<O> table =
      OptionTable<O>("scene", "the tabletop: objects, containers, placement")
          .text("object_library", &O::object_library, "object and container library, relative to this config file")
          .texts("objects", &O::objects, "candidate target objects (and distractors)")
          .texts("containers", &O::containers, "candidate goal containers")
          .integer("distractors", &O::distractors, 0, 6, "extra objects on the table")
          .vector("table_size", &O::table_size, 0.2, 5.0, "table top x, y (m); top at z = 0")
          .vector("table_center", &O::table_center, -5.0, 5.0, "table centre x, y (m)")
          .vector("workspace_x", &O::workspace_x, -2.0, 2.0, "range of object x (m)", true)
          .vector("workspace_y", &O::workspace_y, -2.0, 2.0, "range of object y (m)", true)
          .number("clearance", &O::clearance, 0.0, 1.0, "free space between objects (m)")
          .integer("placement_tries", &O::placement_tries, 1, 100000, "tries before a scene is refused")
          .texts("instruction_templates", &O::instruction_templates, "instruction templates: {object}, {container}, {prep}");
  return table;
}

ParamList scene_params() { return scene_table().params(); }
SceneOptions scene_options(const Params& section) { return scene_table().read(section); }

SceneInstance sample_scene(const SceneOptions& o, const ObjectLibrary& library,
                           const RobotKinematics& kin, std::uint64_t seed) {
  if (o.objects.empty()) throw ConfigError("scene.objects is empty: name at least one object");
  if (o.containers.empty()) throw ConfigError("scene.containers is empty: name at least one container");
  std::mt19937_64 rng(mix(seed, 1));
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto pick = [&](size_t n) { return std::uniform_int_distribution<size_t>(0, n - 1)(rng); };

  SceneInstance s;
  s.table_height = 0.0;
  const std::string target_kind = o.objects[pick(o.objects.size())];
  const std::string container_kind = o.containers[pick(o.containers.size())];
  const LibraryItem& target = library.object(target_kind, "scene.objects");
  const LibraryItem& container = library.container(container_kind, "scene.containers");
  std::vector<const LibraryItem*> distractors;
  std::vector<std::string> pool;
  for (const auto& n : o.objects)
    if (n != target_kind) pool.push_back(n);
  for (int i = 0; i < o.distractors && !pool.empty(); ++i) {
    const size_t k = pick(pool.size());
    distractors.push_back(&library.object(pool[k], "scene.objects"));
    pool.erase(pool.begin() + static_cast<long>(k));
  }

  const double thickness = 0.04;
  s.bodies.push_back(box_body("table", BodySpec::Role::kTable,
                              Vec3(o.table_size.x(), o.table_size.y(), thickness),
                              Vec3(o.table_center.x(), o.table_center.y(), -thickness / 2),
                              {0.62f, 0.48f, 0.34f, 1.0f}));
  s.bodies.push_back(box_body("floor", BodySpec::Role::kStatic, Vec3(12, 12, 0.02), Vec3(0.4, 0, -0.76),
                              {0.35f, 0.36f, 0.38f, 1.0f}));

  // Place the container, then the target, then distractors; each must clear the others and be
  // reachable from above.
  struct Placed {
    Eigen::Vector2d xy;
    double radius;
  };
  const VecX home = kin.spec().home;
  for (int attempt = 0;; ++attempt) {
    if (attempt >= o.placement_tries)
      throw ConfigError("scene: could not place the " + container_kind + ", the " + target_kind +
                        " and " + std::to_string(distractors.size()) + " distractor(s) apart and " +
                        "within reach after " + std::to_string(o.placement_tries) +
                        " tries (scene.placement_tries); enlarge scene.workspace_x / workspace_y "
                        "or use fewer distractors");
    std::vector<Placed> placed;
    std::vector<Pose> poses;
    bool ok = true;
    auto place = [&](const LibraryItem& item, double above) -> bool {
      for (int t = 0; t < 30; ++t) {
        const Eigen::Vector2d xy(uniform(o.workspace_x.x(), o.workspace_x.y()),
                                 uniform(o.workspace_y.x(), o.workspace_y.y()));
        bool clear = true;
        for (const Placed& p : placed)
          clear = clear && (p.xy - xy).norm() > p.radius + item.footprint + o.clearance;
        if (!clear) continue;
        const double yaw = uniform(-M_PI, M_PI);
        const Pose pose = planar_pose(xy.x(), xy.y(), s.table_height - item.bottom, yaw);
        if (above > 0) {
          const Vec3 reach(xy.x(), xy.y(), s.table_height + item.top - item.bottom + above);
          if (!kin.solve_ik(top_down(reach, yaw), home).ok) continue;
        }
        placed.push_back({xy, item.footprint});
        poses.push_back(pose);
        return true;
      }
      return false;
    };
    ok = place(container, 0.15) && place(target, 0.10);
    for (const LibraryItem* d : distractors) ok = ok && place(*d, 0.0);
    if (!ok) continue;
    s.bodies.push_back(item_body(container, "container", BodySpec::Role::kContainer, false, poses[0]));
    s.bodies.push_back(item_body(target, "object", BodySpec::Role::kObject, true, poses[1]));
    for (size_t i = 0; i < distractors.size(); ++i)
      s.bodies.push_back(item_body(*distractors[i], "distractor" + std::to_string(i),
                                   BodySpec::Role::kDistractor, true, poses[2 + i]));
    break;
  }
  s.target = "object";
  s.container = "container";
  s.target_kind = target_kind;
  s.container_kind = container_kind;
  s.object_half_height = -target.bottom;

  // An empty list of templates stands for the first default one.
  const std::vector<std::string> first_default{SceneOptions{}.instruction_templates.front()};
  const auto& templates = o.instruction_templates.empty() ? first_default : o.instruction_templates;
  std::mt19937_64 irng(mix(seed, 4));
  std::string text = templates[std::uniform_int_distribution<size_t>(0, templates.size() - 1)(irng)];
  text = fill(text, "{object}", target.display_name);
  text = fill(text, "{container}", container.display_name);
  s.instruction = fill(text, "{prep}", container.preposition);
  return s;
}

}  // namespace densereward
