#include "core/robot/mjcf_robot.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string_view>

#include "core/common/errors.h"
#include "core/common/seed_hash.h"
#include "core/robot/mesh_loader.h"

namespace densereward {
namespace {

// mju_error would print and exit; a bad model must be a ConfigError instead. The physics plugins
// install handlers of the same kind; whichever came first stays.
void on_mujoco_error(const char* msg) { throw std::runtime_error(std::string("MuJoCo error: ") + msg); }

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

ModelPtr compile(const std::string& file, const std::string& what) {
  // The XML parser and compiler keep process-wide state in MuJoCo 2.2.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  install_mujoco_error_handler();
  char error[2048] = {0};
  mjModel* m = nullptr;
  try {
    m = mj_loadXML(file.c_str(), nullptr, error, sizeof(error));
  } catch (const std::exception& e) {
    throw ConfigError(what + " '" + file + "': " + e.what());
  }
  if (m == nullptr) {
    std::string msg = error;
    std::replace(msg.begin(), msg.end(), '\n', ' ');
    while (!msg.empty() && msg.back() == ' ') msg.pop_back();
    const bool mujoco3 = msg.find("unrecognized attribute") != std::string::npos ||
                         msg.find("unrecognized element") != std::string::npos ||
                         msg.find("invalid keyword") != std::string::npos;
    throw ConfigError(what + " '" + file + "' does not compile in MuJoCo " + std::string(mj_versionString()) + ": " +
                      msg +
                      (mujoco3 ? " (an attribute or value of a later MuJoCo: remove it or use the 2.2 equivalent, "
                                 "docs/robots-scenes-cameras.md lists those known)"
                               : ""));
  }
  return ModelPtr(m);
}

Pose pose_of(const mjtNum* pos, const mjtNum* quat) {
  Pose p = Pose::Identity();
  p.linear() = Quat(quat[0], quat[1], quat[2], quat[3]).normalized().toRotationMatrix();
  p.translation() = Vec3(pos[0], pos[1], pos[2]);
  return p;
}

Pose translation(const Vec3& v) {
  Pose p = Pose::Identity();
  p.translation() = v;
  return p;
}

std::string name_of(const mjModel* m, mjtObj type, int id, const std::string& fallback) {
  const char* n = mj_id2name(m, type, id);
  return n != nullptr && *n != '\0' ? std::string(n) : fallback;
}

// One compiled file read into links and joints.
class TreeReader {
 public:
  // `root`: the robot's root body in a scene (empty: the worldbody's one body).
  TreeReader(const mjModel* m, std::string file, const std::vector<std::string>& fingers, std::string root = "")
      : m_(m), file_(std::move(file)), fingers_(fingers), root_name_(std::move(root)) {}

  // Fills links and joints (the root body first); returns the root body's pose in the file's world.
  Pose read(RobotSpec& spec) {
    root_ = root_name_.empty() ? find_root() : named_root();
    check_constraints();
    anchor_.assign(static_cast<size_t>(m_->nbody), Vec3::Zero());
    for (int b = root_; b < m_->nbody; ++b) {
      if (b != root_ && !below_root(b)) continue;
      read_body(b, spec);
    }
    return pose_of(m_->body_pos + 3 * root_, m_->body_quat + 4 * root_);
  }

  // Body b's geoms in the frame `to_link` maps its body frame to: those that can touch something
  // (contype or conaffinity nonzero) into `collisions`, the others into `visuals`.
  void body_geometry(int b, const Pose& to_link, std::vector<Geometry>& collisions, std::vector<Geometry>& visuals) {
    const std::string name = body_name(b);
    for (int g = 0; g < m_->ngeom; ++g) {
      if (m_->geom_bodyid[g] != b) continue;
      Geometry geom = geometry(g, to_link, name);
      if (m_->geom_contype[g] != 0 || m_->geom_conaffinity[g] != 0)
        collisions.push_back(std::move(geom));
      else
        visuals.push_back(std::move(geom));
    }
  }

  [[nodiscard]] std::string body_name(int b) const { return name_of(m_, mjOBJ_BODY, b, "body" + std::to_string(b)); }
  [[nodiscard]] const Vec3& anchor(int b) const { return anchor_[static_cast<size_t>(b)]; }
  [[nodiscard]] int root() const { return root_; }

 private:
  [[nodiscard]] std::string where() const { return "MJCF '" + file_ + "'"; }

  bool below_root(int b) const {
    for (int p = b; p > 0; p = m_->body_parentid[p])
      if (p == root_) return true;
    return false;
  }

  // The worldbody holds the robot's one root body and nothing else that simulates.
  int find_root() const {
    std::vector<int> roots;
    for (int b = 1; b < m_->nbody; ++b)
      if (m_->body_parentid[b] == 0) roots.push_back(b);
    for (int g = 0; g < m_->ngeom; ++g)
      if (m_->geom_bodyid[g] == 0)
        throw ConfigError(where() + ": the worldbody has a geom of its own ('" +
                          name_of(m_, mjOBJ_GEOM, g, "geom" + std::to_string(g)) +
                          "'), as a scene file has; give the robot's own file (the product makes the table and floor)");
    if (roots.size() != 1) {
      std::string names;
      for (int b : roots) names += (names.empty() ? "" : ", ") + body_name(b);
      throw ConfigError(where() + ": the worldbody must hold exactly one body, the robot's root, but holds " +
                        std::to_string(roots.size()) + (names.empty() ? "" : " (" + names + ")"));
    }
    if (m_->body_jntnum[roots[0]] != 0)
      throw ConfigError(where() + ": the root body '" + body_name(roots[0]) +
                        "' has a joint; the arm's base is welded to the world at robot.base_position");
    return roots[0];
  }

  // A scene's robot: the named body and what hangs from it; the rest of the scene is not read here.
  int named_root() const {
    const int b = mj_name2id(m_, mjOBJ_BODY, root_name_.c_str());
    if (b < 0) throw ConfigError(where() + " has no body named '" + root_name_ + "' (the robot's root)");
    if (m_->body_jntnum[b] != 0)
      throw ConfigError(where() + ": the robot's root body '" + root_name_ + "' has a joint");
    return b;
  }

  // What the RobotSpec cannot hold is refused here, by name, before anything is built (in a scene,
  // what touches the robot's bodies only).
  void check_constraints() const {
    auto in_robot = [&](int body) { return body >= 0 && (body == root_ || below_root(body)); };
    for (int e = 0; e < m_->neq; ++e) {
      const bool joints = m_->eq_type[e] == mjEQ_JOINT;
      const int a = m_->eq_obj1id[e], b = m_->eq_obj2id[e];
      const bool touches = joints ? in_robot(m_->jnt_bodyid[a]) || (b >= 0 && in_robot(m_->jnt_bodyid[b]))
                           : m_->eq_type[e] == mjEQ_CONNECT || m_->eq_type[e] == mjEQ_WELD ? in_robot(a) || in_robot(b)
                                                                                            : true;
      if (!touches) continue;
      // An unnamed constraint is named by what it joins (Menagerie's are unnamed).
      const bool bodies = m_->eq_type[e] == mjEQ_CONNECT || m_->eq_type[e] == mjEQ_WELD;
      const std::string name = name_of(
          m_, mjOBJ_EQUALITY, e,
          "#" + std::to_string(e) +
              (bodies ? " between bodies " + body_name(m_->eq_obj1id[e]) + " and " +
                            (m_->eq_obj2id[e] >= 0 ? body_name(m_->eq_obj2id[e]) : std::string("world"))
                      : std::string()));
      if (m_->eq_type[e] != mjEQ_JOINT)
        throw ConfigError(where() + ": equality constraint '" + name + "' (" +
                          (m_->eq_type[e] == mjEQ_CONNECT ? "connect"
                           : m_->eq_type[e] == mjEQ_WELD  ? "weld"
                           : m_->eq_type[e] == mjEQ_TENDON ? "tendon"
                                                            : "distance") +
                          ") closes a loop or couples a tendon; the robot model is a tree of joints and holds "
                          "only joint couplings of the form q1 = a + b q2");
      const mjtNum* c = m_->eq_data + mjNEQDATA * e;
      if (m_->eq_obj2id[e] < 0 || c[2] != 0 || c[3] != 0 || c[4] != 0)
        throw ConfigError(where() + ": equality constraint '" + name +
                          "' is not a linear coupling of two joints (polycoef beyond its first two terms, or one "
                          "joint held at a constant)");
    }
    for (int a = 0; a < m_->nu; ++a)
      if (m_->actuator_trntype[a] != mjTRN_JOINT && root_name_.empty())
        throw ConfigError(where() + ": actuator '" + name_of(m_, mjOBJ_ACTUATOR, a, "actuator " + std::to_string(a)) +
                          "' drives a tendon, site or slider-crank, not a joint; the robot model drives joints "
                          "only (a gripper coupled through a tendon is not supported)");
  }

  // The largest force the actuators on joint j may apply (0: none declared).
  double effort_limit(int j) const {
    double effort = 0;
    for (int a = 0; a < m_->nu; ++a) {
      if (m_->actuator_trnid[2 * a] != j) continue;
      if (m_->actuator_forcelimited[a])
        effort = std::max({effort, std::abs(m_->actuator_forcerange[2 * a]), std::abs(m_->actuator_forcerange[2 * a + 1])});
      else if (m_->actuator_ctrllimited[a] && m_->actuator_gaintype[a] == mjGAIN_FIXED &&
               m_->actuator_biastype[a] == mjBIAS_NONE)  // a motor: force = gear * control
        effort = std::max(effort, std::abs(m_->actuator_gear[6 * a]) *
                                      std::max(std::abs(m_->actuator_ctrlrange[2 * a]),
                                               std::abs(m_->actuator_ctrlrange[2 * a + 1])));
    }
    return effort;
  }

  Geometry geometry(int g, const Pose& to_link, const std::string& body) {
    Geometry out;
    out.name = name_of(m_, mjOBJ_GEOM, g, body + "_geom" + std::to_string(g));
    out.origin = to_link * pose_of(m_->geom_pos + 3 * g, m_->geom_quat + 4 * g);
    const mjtNum* s = m_->geom_size + 3 * g;
    const int mat = m_->geom_matid[g];
    const float* rgba = mat >= 0 ? m_->mat_rgba + 4 * mat : m_->geom_rgba + 4 * g;
    out.rgba = Eigen::Vector4f(rgba[0], rgba[1], rgba[2], rgba[3]);
    switch (m_->geom_type[g]) {
      case mjGEOM_SPHERE: out.type = Geometry::Type::kSphere; out.size = Vec3(s[0], 0, 0); break;
      case mjGEOM_CAPSULE: out.type = Geometry::Type::kCapsule; out.size = Vec3(s[0], 2 * s[1], 0); break;
      case mjGEOM_CYLINDER: out.type = Geometry::Type::kCylinder; out.size = Vec3(s[0], 2 * s[1], 0); break;
      case mjGEOM_BOX: out.type = Geometry::Type::kBox; out.size = 2 * Vec3(s[0], s[1], s[2]); break;
      case mjGEOM_MESH: out.type = Geometry::Type::kMesh; out.mesh = mesh(m_->geom_dataid[g]); break;
      default:
        throw ConfigError(where() + ": geom '" + out.name + "' of body '" + body + "' is a " +
                          (m_->geom_type[g] == mjGEOM_ELLIPSOID ? "ellipsoid"
                           : m_->geom_type[g] == mjGEOM_PLANE   ? "plane"
                                                                : "height field") +
                          "; robot links are boxes, spheres, capsules, cylinders and meshes");
    }
    return out;
  }

  // The compiled mesh (scaled, and centred as MuJoCo centres it: geom_pos and geom_quat already
  // account for that), shared by every geom that uses it.
  std::shared_ptr<const TriangleMesh> mesh(int id) {
    if (auto it = meshes_.find(id); it != meshes_.end()) return it->second;
    const float* v = m_->mesh_vert + 3 * m_->mesh_vertadr[id];
    const int* f = m_->mesh_face + 3 * m_->mesh_faceadr[id];
    const size_t nv = static_cast<size_t>(m_->mesh_vertnum[id]), nf = static_cast<size_t>(m_->mesh_facenum[id]);
    // The same compiled mesh in another model (every demonstration of a file has the robot's) is
    // converted once per process: winding a robot's worth of visual meshes costs more than the
    // rest of reading it.
    const std::uint64_t key =
        fnv1a64(std::string_view(reinterpret_cast<const char*>(f), nf * 3 * sizeof(int)),
                fnv1a64(std::string_view(reinterpret_cast<const char*>(v), nv * 3 * sizeof(float))));
    static std::mutex cache_mutex;
    static std::map<std::uint64_t, std::shared_ptr<const TriangleMesh>> cache;
    {
      std::lock_guard<std::mutex> lock(cache_mutex);
      if (auto it = cache.find(key); it != cache.end()) return meshes_[id] = it->second;
    }
    auto mesh = std::make_shared<TriangleMesh>();
    mesh->source = file_ + " mesh '" + name_of(m_, mjOBJ_MESH, id, "mesh" + std::to_string(id)) + "'";
    for (size_t i = 0; i < nv; ++i) mesh->vertices.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
    for (size_t i = 0; i < nf; ++i) mesh->faces.emplace_back(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
    // MuJoCo compiles a file's faces as written; the engines that get them as vertex lists refuse
    // faces wound against their neighbours (robosuite's visual OBJ parts have some), so they are
    // wound as a loaded mesh file's are.
    (void)orient_faces(*mesh);
    std::lock_guard<std::mutex> lock(cache_mutex);
    cache[key] = mesh;
    meshes_[id] = mesh;
    return mesh;
  }

  bool is_finger(int j) const {
    const std::string name = name_of(m_, mjOBJ_JOINT, j, "");
    if (std::find(fingers_.begin(), fingers_.end(), name) != fingers_.end()) return true;
    for (int e = 0; e < m_->neq; ++e)  // coupled to a finger: a finger too (a mimic twin)
      if (m_->eq_type[e] == mjEQ_JOINT && m_->eq_obj1id[e] == j && m_->eq_obj2id[e] >= 0 &&
          std::find(fingers_.begin(), fingers_.end(), name_of(m_, mjOBJ_JOINT, m_->eq_obj2id[e], "")) != fingers_.end())
        return true;
    return false;
  }

  // -1 for a finger's slide joint whose range is negative (its value is negated), else 1.
  double sign_of(int j) const {
    const bool negative = m_->jnt_limited[j] && m_->jnt_range[2 * j + 1] <= 0 && m_->jnt_range[2 * j] < 0;
    return m_->jnt_type[j] == mjJNT_SLIDE && negative && is_finger(j) ? -1.0 : 1.0;
  }

  void read_body(int b, RobotSpec& spec) {
    const std::string name = body_name(b);
    if (m_->body_jntnum[b] > 1)
      throw ConfigError(where() + ": body '" + name + "' has " + std::to_string(m_->body_jntnum[b]) +
                        " joints; the robot model gives each link one joint (split the body)");
    LinkSpec link;
    link.name = name;
    JointSpec joint;
    if (m_->body_jntnum[b] == 1) {
      const int j = m_->body_jntadr[b];
      joint.name = name_of(m_, mjOBJ_JOINT, j, name + "_joint");
      const int type = m_->jnt_type[j];
      if (type != mjJNT_HINGE && type != mjJNT_SLIDE)
        throw ConfigError(where() + ": joint '" + joint.name + "' of body '" + name + "' is a " +
                          (type == mjJNT_BALL ? "ball" : "free") + " joint; robot joints are hinges and slides");
      anchor_[static_cast<size_t>(b)] = Vec3(m_->jnt_pos[3 * j], m_->jnt_pos[3 * j + 1], m_->jnt_pos[3 * j + 2]);
      joint.axis = Vec3(m_->jnt_axis[3 * j], m_->jnt_axis[3 * j + 1], m_->jnt_axis[3 * j + 2]).normalized();
      const bool limited = m_->jnt_limited[j] != 0;
      if (type == mjJNT_SLIDE && !limited)
        throw ConfigError(where() + ": slide joint '" + joint.name + "' has no range; give it limited=\"true\" range=");
      joint.type = type == mjJNT_SLIDE ? JointSpec::Type::kPrismatic
                   : limited           ? JointSpec::Type::kRevolute
                                       : JointSpec::Type::kContinuous;
      joint.lower = limited ? m_->jnt_range[2 * j] : 0.0;
      joint.upper = limited ? m_->jnt_range[2 * j + 1] : 0.0;
      const int dof = m_->jnt_dofadr[j];
      joint.damping = m_->dof_damping[dof];
      joint.friction = m_->dof_frictionloss[dof];
      joint.effort_limit = effort_limit(j);
      const double sign = sign_of(j);
      if (sign < 0) {
        joint.axis = -joint.axis;  // q' = -q: the same link poses, opening positive
        const double lower = joint.lower;
        joint.lower = -joint.upper;
        joint.upper = -lower;
      }
      for (int e = 0; e < m_->neq; ++e)
        if (m_->eq_obj1id[e] == j) {
          const int src = m_->eq_obj2id[e];
          const mjtNum* c = m_->eq_data + mjNEQDATA * e;
          // q1 - q1_0 = c0 + c1 (q2 - q2_0), q_0 the joints' reference positions, each q the
          // file's value: sign times the RobotSpec's.
          const double q1_0 = m_->qpos0[m_->jnt_qposadr[j]], q2_0 = m_->qpos0[m_->jnt_qposadr[src]];
          joint.mimic_joint = name_of(m_, mjOBJ_JOINT, src, "joint" + std::to_string(src));
          joint.mimic_multiplier = sign * c[1] * sign_of(src);
          joint.mimic_offset = sign * (q1_0 + c[0] - c[1] * q2_0);
        }
    } else {
      joint.name = name + "_fixed";
      joint.type = JointSpec::Type::kFixed;
    }
    const Pose to_link = translation(-anchor_[static_cast<size_t>(b)]);
    // Inertia: the body's principal frame (ipos, iquat, diagonal) into the link frame.
    link.inertial.mass = m_->body_mass[b];
    const Pose principal = to_link * pose_of(m_->body_ipos + 3 * b, m_->body_iquat + 4 * b);
    link.inertial.com = principal.translation();
    const Vec3 diag(m_->body_inertia[3 * b], m_->body_inertia[3 * b + 1], m_->body_inertia[3 * b + 2]);
    link.inertial.inertia = principal.linear() * diag.asDiagonal() * principal.linear().transpose();
    body_geometry(b, to_link, link.collisions, link.visuals);
    spec.links.push_back(std::move(link));
    if (b == root_) return;
    const int parent = m_->body_parentid[b];
    joint.parent = body_name(parent);
    joint.child = name;
    joint.origin = translation(-anchor_[static_cast<size_t>(parent)]) *
                   pose_of(m_->body_pos + 3 * b, m_->body_quat + 4 * b) * translation(anchor_[static_cast<size_t>(b)]);
    spec.joints.push_back(std::move(joint));
  }

  const mjModel* m_;
  std::string file_;
  std::vector<std::string> fingers_;
  std::string root_name_;
  int root_ = 0;
  std::vector<Vec3> anchor_;  // each body's joint anchor in the body frame: the link frame's origin
  std::map<int, std::shared_ptr<const TriangleMesh>> meshes_;
};

void check_unique_names(const RobotSpec& spec) {
  std::set<std::string> links, joints;
  for (const LinkSpec& l : spec.links)
    if (!links.insert(l.name).second)
      throw ConfigError("MJCF robot '" + spec.source + "': two bodies are named '" + l.name +
                        "' (the arm's and the gripper's names must differ)");
  for (const JointSpec& j : spec.joints)
    if (!joints.insert(j.name).second)
      throw ConfigError("MJCF robot '" + spec.source + "': two joints are named '" + j.name + "'");
}

}  // namespace

void install_mujoco_error_handler() {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  if (mju_user_error == nullptr) mju_user_error = on_mujoco_error;
}

RobotSpec mjcf_robot_subtree(const mjModel* model, const std::string& root, const std::vector<std::string>& fingers,
                             const std::string& what) {
  RobotSpec spec;
  spec.source = what;
  TreeReader reader(model, what, fingers, root);
  spec.base_pose = reader.read(spec);
  spec.base_link = root;
  spec.name = root;
  check_unique_names(spec);
  return spec;
}

MjcfBody mjcf_body(const mjModel_* model, const std::string& body, const std::string& what) {
  const int b = mj_name2id(model, mjOBJ_BODY, body.c_str());
  if (b < 0) throw ConfigError(what + ": its model has no body named '" + body + "'");
  MjcfBody out;
  TreeReader reader(model, what, {});
  reader.body_geometry(b, Pose::Identity(), out.collisions, out.visuals);
  out.inertial.mass = model->body_mass[b];
  Pose principal = Pose::Identity();
  principal.linear() = Quat(model->body_iquat[4 * b], model->body_iquat[4 * b + 1], model->body_iquat[4 * b + 2],
                            model->body_iquat[4 * b + 3]).normalized().toRotationMatrix();
  out.inertial.com = Vec3(model->body_ipos[3 * b], model->body_ipos[3 * b + 1], model->body_ipos[3 * b + 2]);
  const Vec3 diag(model->body_inertia[3 * b], model->body_inertia[3 * b + 1], model->body_inertia[3 * b + 2]);
  out.inertial.inertia = principal.linear() * diag.asDiagonal() * principal.linear().transpose();
  return out;
}

RobotSpec load_mjcf_robot_tree(const MjcfRobotFiles& files) {
  RobotSpec spec;
  spec.source = files.arm + (files.gripper.empty() ? "" : " + " + files.gripper);
  const ModelPtr arm = compile(files.arm, "robot MJCF");
  TreeReader arm_reader(arm.get(), files.arm, files.finger_joints);
  spec.base_pose = arm_reader.read(spec);
  spec.base_link = arm_reader.body_name(arm_reader.root());
  spec.name = arm->names != nullptr ? std::string(arm->names) : "";  // the model's name comes first
  if (spec.name.empty()) spec.name = spec.base_link;
  if (files.gripper.empty()) {
    if (!files.attach.empty())
      throw ConfigError("robot.gripper_attach is '" + files.attach + "' but robot.gripper_mjcf is not given");
    check_unique_names(spec);
    return spec;
  }
  if (files.attach.empty())
    throw ConfigError("robot.gripper_attach: name the body or site of '" + files.arm + "' the gripper '" +
                      files.gripper + "' is fixed to");
  // Where the gripper goes: a body of the arm, or a site (its body, at the site's pose).
  int body = mj_name2id(arm.get(), mjOBJ_BODY, files.attach.c_str());
  Pose at = Pose::Identity();
  if (body < 0) {
    const int site = mj_name2id(arm.get(), mjOBJ_SITE, files.attach.c_str());
    if (site < 0)
      throw ConfigError("robot.gripper_attach: '" + files.arm + "' has no body or site named '" + files.attach + "'");
    body = arm->site_bodyid[site];
    at = pose_of(arm->site_pos + 3 * site, arm->site_quat + 4 * site);
  }
  const std::string attach_link = arm_reader.body_name(body);
  if (std::none_of(spec.links.begin(), spec.links.end(), [&](const LinkSpec& l) { return l.name == attach_link; }))
    throw ConfigError("robot.gripper_attach: '" + files.attach + "' is not part of the arm's body tree in '" +
                      files.arm + "'");
  const ModelPtr gripper = compile(files.gripper, "gripper MJCF");
  TreeReader gripper_reader(gripper.get(), files.gripper, files.finger_joints);
  const size_t first = spec.links.size();
  const Pose root = gripper_reader.read(spec);
  JointSpec mount;
  mount.name = attach_link + "_to_" + spec.links[first].name;
  mount.type = JointSpec::Type::kFixed;
  mount.parent = attach_link;
  mount.child = spec.links[first].name;
  mount.origin = translation(-arm_reader.anchor(body)) * at * root;
  // The mount joins the gripper's root before its own joints (tree order: parents first).
  const size_t arm_joints = first - 1;  // the arm's links but its root each have one joint
  spec.joints.insert(spec.joints.begin() + static_cast<std::ptrdiff_t>(arm_joints), mount);
  check_unique_names(spec);
  return spec;
}

}  // namespace densereward
