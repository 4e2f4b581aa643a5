#include "core/robot/robot_loader.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/common/errors.h"
#include "core/robot/mesh_loader.h"
#include "core/robot/mjcf_robot.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// urdfdom reports parse errors through console_bridge; collect them for our message instead of
// letting them go to stderr.
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) lines += (lines.empty() ? "" : "; ") + text;
  }
  std::string lines;
};

Pose to_pose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Pose out = Pose::Identity();
  out.linear() = Quat(w, x, y, z).normalized().toRotationMatrix();
  out.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  return out;
}

// package://pkg/rest and file:// URLs, relative paths against the URDF's folder and its parents.
std::string resolve_mesh_path(const std::string& filename, const fs::path& urdf_dir) {
  std::string name = filename;
  if (name.rfind("file://", 0) == 0) return name.substr(7);
  std::vector<fs::path> candidates;
  if (name.rfind("package://", 0) == 0) {
    std::string rest = name.substr(10);
    const auto slash = rest.find('/');
    const std::string inside = slash == std::string::npos ? rest : rest.substr(slash + 1);
    for (fs::path dir = urdf_dir; !dir.empty(); dir = dir.parent_path()) {
      candidates.push_back(dir / inside);
      candidates.push_back(dir / rest);
      if (dir == dir.parent_path()) break;
    }
  } else if (fs::path(name).is_absolute()) {
    return name;
  } else {
    candidates.push_back(urdf_dir / name);
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c.lexically_normal().string();
  }
  return candidates.empty() ? name : candidates.front().lexically_normal().string();
}

Geometry to_geometry(const urdf::GeometrySharedPtr& g, const urdf::Pose& origin,
                     const fs::path& urdf_dir, const std::string& link, const std::string& name) {
  Geometry out;
  out.origin = to_pose(origin);
  out.name = name;
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*g);
      out.type = Geometry::Type::kBox;
      out.size = Vec3(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::SPHERE: {
      out.type = Geometry::Type::kSphere;
      out.size = Vec3(static_cast<const urdf::Sphere&>(*g).radius, 0, 0);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = static_cast<const urdf::Cylinder&>(*g);
      out.type = Geometry::Type::kCylinder;
      out.size = Vec3(c.radius, c.length, 0);
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = static_cast<const urdf::Mesh&>(*g);
      out.type = Geometry::Type::kMesh;
      const std::string path = resolve_mesh_path(m.filename, urdf_dir);
      std::error_code ec;
      if (!fs::is_regular_file(path, ec))  // named as the URDF names it, with where it was looked for
        throw ConfigError("mesh '" + m.filename + "' (link '" + link + "') does not exist: looked for " + path +
                          (m.filename.rfind("package://", 0) == 0 ? " and in every folder above the URDF's" : ""));
      out.mesh = load_mesh(path, Vec3(m.scale.x, m.scale.y, m.scale.z), "link '" + link + "'");
      break;
    }
  }
  return out;
}

JointSpec::Type to_joint_type(int t) {
  switch (t) {
    case urdf::Joint::REVOLUTE: return JointSpec::Type::kRevolute;
    case urdf::Joint::CONTINUOUS: return JointSpec::Type::kContinuous;
    case urdf::Joint::PRISMATIC: return JointSpec::Type::kPrismatic;
    case urdf::Joint::FLOATING: return JointSpec::Type::kFloating;
    case urdf::Joint::PLANAR: return JointSpec::Type::kPlanar;
    default: return JointSpec::Type::kFixed;
  }
}

// The offset of the first byte that is not valid UTF-8 (or is NUL), or npos. TinyXML, which
// urdfdom parses with, steps over a UTF-8 lead byte by its declared length even past the end of
// the text (a heap over-read found by tests/fuzz/fuzz_urdf), so the text is checked first. Written
// here because no library of the build exposes a UTF-8 check.
size_t invalid_utf8(const std::string& s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (c == 0 || len == 0 || (len == 2 && c < 0xC2) || i + len > s.size()) return i;
    for (size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(s[i + k]) & 0xC0) != 0x80) return i;
    i += len;
  }
  return std::string::npos;
}

// The URDF text of `file`, parsed by urdfdom; ConfigError naming the file when it cannot be read,
// is not UTF-8 or does not parse (with urdfdom's own messages).
urdf::ModelInterfaceSharedPtr parse_urdf_file(const std::string& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw ConfigError(what + " '" + file + "' does not exist or cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  if (const size_t bad = invalid_utf8(ss.str()); bad != std::string::npos)
    throw ConfigError(what + " '" + file + "' is not UTF-8 text (byte " + std::to_string(bad) + ")");
  static std::mutex mutex;  // console_bridge's handler is process-global
  std::lock_guard<std::mutex> lock(mutex);
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(ss.str());
  console_bridge::restorePreviousOutputHandler();
  if (!model && ss.str().find("<mujoco") != std::string::npos)
    throw ConfigError(what + " '" + file + "' is an MJCF (MuJoCo XML) model, not a URDF: " +
                      (what == "robot URDF" ? std::string("give it as robot.mjcf (robot.urdf is for URDF files)")
                                            : std::string("objects are read from URDF or mesh files")));
  if (!model)
    throw ConfigError(what + " '" + file + "' does not parse: " + (handler.lines.empty() ? "invalid URDF" : handler.lines));
  return model;
}

// One URDF link: its inertial (inertia turned into the link frame), visuals and collisions, mesh
// paths relative to `dir`.
LinkSpec link_spec(const urdf::Link& link, const fs::path& dir) {
  LinkSpec ls;
  ls.name = link.name;
  if (link.inertial) {
    const auto& i = *link.inertial;
    ls.inertial.mass = i.mass;
    const Pose frame = to_pose(i.origin);
    ls.inertial.com = frame.translation();
    Eigen::Matrix3d I;
    I << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    ls.inertial.inertia = frame.linear() * I * frame.linear().transpose();
  }
  int k = 0;
  for (const auto& v : link.visual_array) {
    if (!v || !v->geometry) continue;
    Geometry g = to_geometry(v->geometry, v->origin, dir, link.name,
                             v->name.empty() ? link.name + "_visual" + std::to_string(k) : v->name);
    if (v->material)
      g.rgba = Eigen::Vector4f(v->material->color.r, v->material->color.g, v->material->color.b, v->material->color.a);
    ls.visuals.push_back(std::move(g));
    ++k;
  }
  k = 0;
  for (const auto& c : link.collision_array) {
    if (!c || !c->geometry) continue;
    ls.collisions.push_back(to_geometry(c->geometry, c->origin, dir, link.name,
                                        c->name.empty() ? link.name + "_collision" + std::to_string(k) : c->name));
    ++k;
  }
  return ls;
}

JointSpec joint_spec(const urdf::Joint& j) {
  JointSpec js;
  js.name = j.name;
  js.type = to_joint_type(j.type);
  js.parent = j.parent_link_name;
  js.child = j.child_link_name;
  js.origin = to_pose(j.parent_to_joint_origin_transform);
  js.axis = Vec3(j.axis.x, j.axis.y, j.axis.z);
  if (js.axis.norm() > 0) js.axis.normalize();
  if (j.limits) {
    js.lower = j.limits->lower;
    js.upper = j.limits->upper;
    js.velocity_limit = j.limits->velocity;
    js.effort_limit = j.limits->effort;
  }
  if (j.dynamics) {
    js.damping = j.dynamics->damping;
    js.friction = j.dynamics->friction;
  }
  if (j.mimic) {
    js.mimic_joint = j.mimic->joint_name;
    js.mimic_multiplier = j.mimic->multiplier;
    js.mimic_offset = j.mimic->offset;
  }
  return js;
}

const JointSpec* find_joint(const RobotSpec& spec, const std::string& name) {
  for (const auto& j : spec.joints)
    if (j.name == name) return &j;
  return nullptr;
}

// The moving joints on the path from the base to the end-effector link.
std::vector<std::string> arm_path(const RobotSpec& spec, const std::string& ee_link, const std::string& what) {
  std::vector<std::string> path;
  for (std::string link = ee_link; link != spec.base_link;) {
    const JointSpec* parent = nullptr;
    for (const auto& j : spec.joints)
      if (j.child == link) parent = &j;
    if (parent == nullptr)
      throw ConfigError(what + ": no path from the base link '" + spec.base_link +
                        "' to the end-effector link '" + ee_link + "'");
    if (parent->type != JointSpec::Type::kFixed) path.insert(path.begin(), parent->name);
    link = parent->parent;
  }
  return path;
}

}  // namespace

std::vector<std::string> arm_joints_to(const RobotSpec& spec, const std::string& ee_link) {
  return arm_path(spec, ee_link, "robot '" + spec.source + "'");
}

void apply_robot_options(RobotSpec& spec, const RobotOptions& o) {
  const std::string& file = spec.source;
  const std::string what = std::string(o.mjcf.empty() ? "robot URDF" : "robot MJCF") + " '" + file + "'";
  if (o.ee_link.empty()) throw ConfigError("robot.ee_link is empty; name the tool centre link of '" + file + "'");
  if (std::none_of(spec.links.begin(), spec.links.end(), [&](const LinkSpec& l) { return l.name == o.ee_link; })) {
    std::string names;
    for (const auto& l : spec.links) names += (names.empty() ? "" : ", ") + l.name;
    throw ConfigError(what + " has no link '" + o.ee_link + "' (robot.ee_link); links: " + names);
  }
  spec.ee_link = o.ee_link;
  const std::vector<std::string> path = arm_path(spec, o.ee_link, what);
  if (o.arm_joints.empty()) {
    spec.arm_joints = path;
  } else {
    for (const auto& name : o.arm_joints)
      if (std::find(path.begin(), path.end(), name) == path.end())
        throw ConfigError("robot.arm_joints: joint '" + name + "' is not on the path from '" + spec.base_link + "' to '" +
                          o.ee_link + "' in '" + file + "'");
    spec.arm_joints = o.arm_joints;
  }
  for (const auto& name : spec.arm_joints) {
    const JointSpec* j = find_joint(spec, name);
    if (j->type != JointSpec::Type::kRevolute && j->type != JointSpec::Type::kPrismatic &&
        j->type != JointSpec::Type::kContinuous)
      throw ConfigError("robot.arm_joints: joint '" + name + "' in '" + file +
                        "' is neither revolute, continuous nor prismatic");
  }
  for (const auto& name : o.finger_joints) {
    const JointSpec* j = find_joint(spec, name);
    if (j == nullptr) throw ConfigError("robot.finger_joints: '" + file + "' has no joint '" + name + "'");
    if (j->type != JointSpec::Type::kPrismatic)
      throw ConfigError("robot.finger_joints: joint '" + name + "' in '" + file + "' is not prismatic");
  }
  spec.finger_joints = o.finger_joints;
  if (o.home.size() != spec.arm_joints.size())
    throw ConfigError("robot.home has " + std::to_string(o.home.size()) + " values but the arm of '" + file + "' has " +
                      std::to_string(spec.arm_joints.size()) + " joints");
  spec.home = Eigen::Map<const VecX>(o.home.data(), static_cast<Eigen::Index>(o.home.size()));
  for (size_t i = 0; i < spec.arm_joints.size(); ++i) {
    const JointSpec* j = find_joint(spec, spec.arm_joints[i]);
    if (j->type != JointSpec::Type::kContinuous && (o.home[i] < j->lower || o.home[i] > j->upper))
      throw ConfigError("robot.home[" + std::to_string(i) + "] = " + std::to_string(o.home[i]) +
                        " is outside the limits of joint '" + j->name + "' [" + std::to_string(j->lower) + ", " +
                        std::to_string(j->upper) + "]");
  }
}

RobotSpec load_robot(const RobotOptions& o) {
  if (!o.mjcf.empty()) {
    RobotSpec spec = load_mjcf_robot_tree({o.mjcf, o.gripper_mjcf, o.gripper_attach, o.finger_joints});
    spec.base_pose = o.base_pose * spec.base_pose;  // the root body's own pose in its file, placed
    apply_robot_options(spec, o);
    return spec;
  }
  const std::string& file = o.urdf;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf_file(file, "robot URDF");
  const fs::path dir = fs::absolute(file).parent_path();
  RobotSpec spec;
  spec.name = model->getName();
  spec.source = file;
  spec.base_pose = o.base_pose;
  spec.base_link = model->getRoot()->name;
  // Links and joints in tree order (breadth first from the root).
  std::deque<urdf::LinkConstSharedPtr> queue{model->getRoot()};
  while (!queue.empty()) {
    urdf::LinkConstSharedPtr link = queue.front();
    queue.pop_front();
    spec.links.push_back(link_spec(*link, dir));
    for (const auto& j : link->child_joints) spec.joints.push_back(joint_spec(*j));
    for (const auto& c : link->child_links) queue.push_back(c);
  }
  apply_robot_options(spec, o);
  return spec;
}

UrdfBody load_urdf_body(const std::string& file) {
  const urdf::ModelInterfaceSharedPtr model = parse_urdf_file(file, "object URDF");
  const fs::path dir = fs::absolute(file).parent_path();
  UrdfBody body;
  body.name = model->getName();
  // Each link's frame in the root link's frame, walking the tree from the root; a moving joint
  // would make the object articulated, which the scene's rigid bodies cannot be.
  struct Item {
    urdf::LinkConstSharedPtr link;
    Pose frame;
  };
  std::deque<Item> queue{{model->getRoot(), Pose::Identity()}};
  double mass = 0;
  Vec3 moment = Vec3::Zero();
  std::vector<std::pair<double, Eigen::Matrix3d>> parts;  // mass, inertia about the link COM (root axes)
  std::vector<Vec3> coms;
  while (!queue.empty()) {
    const Item item = queue.front();
    queue.pop_front();
    LinkSpec ls = link_spec(*item.link, dir);
    for (Geometry& g : ls.collisions) g.origin = item.frame * g.origin;
    for (Geometry& g : ls.visuals) g.origin = item.frame * g.origin;
    body.collisions.insert(body.collisions.end(), ls.collisions.begin(), ls.collisions.end());
    body.visuals.insert(body.visuals.end(), ls.visuals.begin(), ls.visuals.end());
    if (item.link->inertial && ls.inertial.mass > 0) {
      const Vec3 com = item.frame * ls.inertial.com;
      const Eigen::Matrix3d R = item.frame.linear();
      parts.emplace_back(ls.inertial.mass, R * ls.inertial.inertia * R.transpose());
      coms.push_back(com);
      mass += ls.inertial.mass;
      moment += ls.inertial.mass * com;
    }
    for (const auto& j : item.link->child_joints) {
      if (j->type != urdf::Joint::FIXED)
        throw ConfigError("object URDF '" + file + "': joint '" + j->name +
                          "' moves; an object is one rigid body (links joined by fixed joints only)");
      const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
      if (child) queue.push_back({child, item.frame * to_pose(j->parent_to_joint_origin_transform)});
    }
  }
  if (body.collisions.empty())
    throw ConfigError("object URDF '" + file + "' has no <collision> geometry: the simulation needs a shape to "
                      "grasp and rest on the table");
  if (mass > 0) {
    // Links' inertias moved to the common centre of mass (parallel axis theorem).
    const Vec3 com = moment / mass;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < parts.size(); ++i) {
      const Vec3 r = coms[i] - com;
      I += parts[i].second + parts[i].first * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
    }
    body.inertial.mass = mass;
    body.inertial.com = com;
    body.inertial.inertia = I;
  }
  return body;
}

}  // namespace densereward
