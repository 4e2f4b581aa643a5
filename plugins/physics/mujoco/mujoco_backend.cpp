#include "mujoco_backend.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>

#include "collision_prefilter.h"
#include "mjcf_builder.h"
#include "densereward/number_text.h"

namespace densereward {
namespace {

// Robot geoms collide with the scene but not with each other (contype 2 / conaffinity 1); scene
// geoms collide with everything (contype 1 / conaffinity 3).
constexpr const char* kRobotGeom = "contype=\"2\" conaffinity=\"1\"";
constexpr const char* kSceneGeom = "contype=\"1\" conaffinity=\"3\"";

// The state that determines the future: time, positions, velocities, actuator activations and
// controls, applied forces, mocap poses and the solver's warm start. Everything else in mjData is
// derived and is recomputed by mj_forward on restore. Copying these few arrays costs microseconds,
// where mj_copyData copies the whole constraint buffer.
class MujocoSimState final : public SimState {
 public:
  MujocoSimState(const mjModel* m, const mjData* d, VecX velocities, double force)
      : time(d->time),
        qpos(d->qpos, d->qpos + m->nq),
        qvel(d->qvel, d->qvel + m->nv),
        act(d->act, d->act + m->na),
        ctrl(d->ctrl, d->ctrl + m->nu),
        qacc_warmstart(d->qacc_warmstart, d->qacc_warmstart + m->nv),
        qfrc_applied(d->qfrc_applied, d->qfrc_applied + m->nv),
        xfrc_applied(d->xfrc_applied, d->xfrc_applied + 6 * m->nbody),
        mocap_pos(d->mocap_pos, d->mocap_pos + 3 * m->nmocap),
        mocap_quat(d->mocap_quat, d->mocap_quat + 4 * m->nmocap),
        target_velocity(std::move(velocities)),
        grip_force(force) {}

  void apply(const mjModel* m, mjData* d) const {
    d->time = time;
    auto put = [](const std::vector<mjtNum>& src, mjtNum* dst) { std::copy(src.begin(), src.end(), dst); };
    put(qpos, d->qpos);
    put(qvel, d->qvel);
    put(act, d->act);
    put(ctrl, d->ctrl);
    put(qacc_warmstart, d->qacc_warmstart);
    put(qfrc_applied, d->qfrc_applied);
    put(xfrc_applied, d->xfrc_applied);
    put(mocap_pos, d->mocap_pos);
    put(mocap_quat, d->mocap_quat);
    mj_forward(m, d);
  }

  double time;
  std::vector<mjtNum> qpos, qvel, act, ctrl, qacc_warmstart, qfrc_applied, xfrc_applied, mocap_pos,
      mocap_quat;
  VecX target_velocity;
  double grip_force;  // lives in the model (actuator force range), so it is saved beside the data
};

}  // namespace

ParamList MujocoBackend::declare_params() {
  return {
      param_double("impratio", 10.0, 1.0, 100.0,
                   "ratio of frictional to normal constraint impedance (10 holds grasped objects)"),
      param_int("noslip_iterations", 0, 0, 100, "noslip solver iterations (0 = off; costs 10-30%)"),
      param_choice("cone", "elliptic", {"elliptic", "pyramidal"}, "friction cone"),
      param_double("solref_time", 0.004, 0.0005, 0.1,
                   "contact time constant in seconds; about 2 timesteps keeps grasps stiff"),
      param_double("friction", 1.0, 0.0, 5.0, "sliding friction of every contact"),
      param_choice("condim", "4", {"3", "4", "6"}, "contact dimensionality (4 adds torsional friction)"),
      param_double("grip_force", 10.0, 0.5, 200.0, "force limit of each finger (N)"),
      param_bool("multiccd", false, "multiple contact points for convex pairs (cylinders at low friction)"),
      param_double("stiffness_per_effort", 40.0, 1.0, 1000.0,
                   "arm position gain per unit of the joint's effort limit (1/rad)"),
      param_double("damping_per_effort", 1.2, 0.0, 100.0,
                   "arm joint damping per unit of the joint's effort limit (s/rad)"),
      param_double("armature", 0.1, 0.0, 10.0, "rotor inertia added to every arm joint (kg m^2)"),
  };
}

MujocoBackend::MujocoBackend(const Params& p) {
  o_.impratio = p.get_double("impratio");
  o_.noslip_iterations = static_cast<int>(p.get_int("noslip_iterations"));
  o_.cone = p.get_string("cone");
  o_.solref_time = p.get_double("solref_time");
  o_.friction = p.get_double("friction");
  o_.condim = std::stoi(p.get_string("condim"));
  o_.multiccd = p.get_bool("multiccd");
  o_.grip_force = p.get_double("grip_force");
  o_.stiffness_per_effort = p.get_double("stiffness_per_effort");
  o_.damping_per_effort = p.get_double("damping_per_effort");
  o_.armature = p.get_double("armature");
  mjcf::install_error_handlers();
  mujoco_prefilter::install();
}

MujocoBackend::MujocoBackend(const MujocoOptions& options) : o_(options) {
  mjcf::install_error_handlers();
  mujoco_prefilter::install();
}

MujocoBackend::~MujocoBackend() { release(); }

void MujocoBackend::release() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
  d_ = nullptr;
  m_ = nullptr;
}

Status MujocoBackend::build(const WorldSpec& world) {
  release();
  const RobotSpec& robot = world.robot;
  std::set<std::string> names;
  for (const auto& l : robot.links)
    if (!names.insert(l.name).second) return Status::error("mujoco: duplicate link name '" + l.name + "'");
  for (const auto& b : world.bodies)
    if (!names.insert(b.name).second)
      return Status::error("mujoco: body '" + b.name + "' has the name of another body or robot link");
  for (const auto& j : robot.joints)
    if (j.type == JointSpec::Type::kFloating || j.type == JointSpec::Type::kPlanar)
      return Status::error("mujoco: joint '" + j.name + "' of robot '" + robot.source +
                           "' is floating or planar; the mujoco backend supports revolute, "
                           "continuous, prismatic and fixed joints");

  auto is_finger = [&](const JointSpec& j) {
    auto listed = [&](const std::string& n) {
      return std::find(robot.finger_joints.begin(), robot.finger_joints.end(), n) !=
             robot.finger_joints.end();
    };
    return listed(j.name) || (!j.mimic_joint.empty() && listed(j.mimic_joint));
  };
  auto is_arm = [&](const std::string& n) {
    return std::find(robot.arm_joints.begin(), robot.arm_joints.end(), n) != robot.arm_joints.end();
  };

  mjcf::MeshAssets assets;
  std::ostringstream body_xml, actuators;
  const std::string contact_attrs = "condim=\"" + std::to_string(o_.condim) + "\"";

  // Robot: nested bodies in tree order.
  std::function<void(const std::string&, int)> write_link = [&](const std::string& link, int depth) {
    const LinkSpec* ls = nullptr;
    for (const auto& l : robot.links)
      if (l.name == link) ls = &l;
    const std::string pad(static_cast<size_t>(depth) * 2, ' ');
    body_xml << pad << mjcf::inertial_xml(ls->inertial) << "\n";
    int k = 0;
    for (const Geometry& g : ls->collisions)
      body_xml << pad << mjcf::geom_xml(g, link + "_c" + std::to_string(k++), kRobotGeom, assets) << "\n";
    for (const JointSpec& j : robot.joints) {
      if (j.parent != link) continue;
      body_xml << pad << "<body name=\"" << j.child << "\" " << mjcf::pose_attrs(j.origin) << ">\n";
      const bool moving = j.type != JointSpec::Type::kFixed;
      if (moving) {
        const bool slide = j.type == JointSpec::Type::kPrismatic;
        body_xml << pad << "  <joint name=\"" << j.name << "\" type=\"" << (slide ? "slide" : "hinge")
                 << "\" axis=\"" << mjcf::vec_text(j.axis) << "\"";
        if (j.type != JointSpec::Type::kContinuous)
          body_xml << " range=\"" << number_text(j.lower) << " " << number_text(j.upper) << "\"";
        const double effort = j.effort_limit > 0 ? j.effort_limit : 50.0;
        if (is_arm(j.name)) {
          body_xml << " damping=\"" << number_text(o_.damping_per_effort * effort) << "\" armature=\""
                   << number_text(o_.armature) << "\"";
          actuators << "<position name=\"" << j.name << "_act\" joint=\"" << j.name << "\" kp=\""
                    << number_text(o_.stiffness_per_effort * effort) << "\" forcelimited=\"true\" forcerange=\""
                    << number_text(-effort) << " " << number_text(effort) << "\"/>\n";
        } else if (is_finger(j)) {
          body_xml << " damping=\"" << number_text(std::max(j.damping, 1.0)) << "\" armature=\"0.001\"";
          actuators << "<position name=\"" << j.name << "_act\" joint=\"" << j.name
                    << "\" kp=\"1000\" forcelimited=\"true\" forcerange=\"" << number_text(-o_.grip_force)
                    << " " << number_text(o_.grip_force) << "\"/>\n";
        } else {
          body_xml << " damping=\"" << number_text(j.damping) << "\"";
        }
        body_xml << "/>\n";
      }
      write_link(j.child, depth + 1);
      body_xml << pad << "</body>\n";
    }
  };
  body_xml << "<body name=\"" << robot.base_link << "\" " << mjcf::pose_attrs(robot.base_pose) << ">\n";
  write_link(robot.base_link, 1);
  body_xml << "</body>\n";

  // Scene bodies.
  for (const BodySpec& b : world.bodies) {
    body_xml << "<body name=\"" << b.name << "\" " << mjcf::pose_attrs(b.pose) << ">\n";
    if (b.dynamic) {
      body_xml << "  <freejoint name=\"" << b.name << "_free\"/>\n";
      body_xml << "  " << mjcf::inertial_xml(b.inertial) << "\n";
    }
    int k = 0;
    const std::string extra = std::string(kSceneGeom) + " friction=\"" + number_text(b.friction * o_.friction) +
                              " 0.005 0.0001\"";
    for (const Geometry& g : b.geoms) {
      if (g.type == Geometry::Type::kPlane && b.dynamic)
        return Status::error("mujoco: body '" + b.name + "' is dynamic but has a plane geometry");
      body_xml << "  " << mjcf::geom_xml(g, b.name + "_g" + std::to_string(k++), extra, assets) << "\n";
    }
    body_xml << "</body>\n";
  }

  std::ostringstream xml;
  xml << "<mujoco model=\"densereward\">\n"
      << "<compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\" "
         "boundmass=\"0.001\" boundinertia=\"1e-7\"/>\n"
      << "<option timestep=\"" << number_text(world.timestep) << "\" integrator=\"Euler\" cone=\"" << o_.cone
      << "\" impratio=\"" << number_text(o_.impratio) << "\" noslip_iterations=\"" << o_.noslip_iterations
      << "\" gravity=\"" << mjcf::vec_text(world.gravity) << "\">\n"
      << "  <flag multiccd=\"" << (o_.multiccd ? "enable" : "disable") << "\"/>\n"
      << "</option>\n"
      // Small buffers: a full-state copy then costs microseconds, not tens of them.
      << "<size njmax=\"800\" nconmax=\"200\" nstack=\"400000\"/>\n"
      << "<default><geom " << contact_attrs << " friction=\"" << number_text(o_.friction)
      << " 0.005 0.0001\" solref=\"" << number_text(o_.solref_time) << " 1\" solimp=\"0.9 0.95 0.001\"/></default>\n"
      << "<asset>\n" << assets.xml() << "</asset>\n"
      << "<worldbody>\n" << body_xml.str() << "</worldbody>\n"
      << "<actuator>\n" << actuators.str() << "</actuator>\n"
      << "</mujoco>\n";
  xml_ = xml.str();

  Result<mjModel*> compiled = mjcf::compile(xml_);
  if (!compiled) return Status::error("mujoco: " + compiled.message());
  m_ = *compiled;
  d_ = mj_makeData(m_);

  // Index maps.
  arm_qpos_.clear();
  arm_dof_.clear();
  arm_act_.clear();
  finger_qpos_.clear();
  finger_act_.clear();
  finger_sign_.clear();
  robot_dofs_.clear();
  link_body_.clear();
  scene_body_.clear();
  body_by_name_.clear();
  body_names_.assign(static_cast<size_t>(m_->nbody), "");
  for (int b = 0; b < m_->nbody; ++b) {
    const char* n = mj_id2name(m_, mjOBJ_BODY, b);
    body_names_[static_cast<size_t>(b)] = n ? n : "world";
    if (n) body_by_name_[n] = b;
  }
  for (const auto& name : robot.arm_joints) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, name.c_str());
    arm_qpos_.push_back(m_->jnt_qposadr[j]);
    arm_dof_.push_back(m_->jnt_dofadr[j]);
    arm_act_.push_back(mj_name2id(m_, mjOBJ_ACTUATOR, (name + "_act").c_str()));
  }
  for (const JointSpec& j : robot.joints) {
    if (!is_finger(j)) continue;
    const int id = mj_name2id(m_, mjOBJ_JOINT, j.name.c_str());
    finger_qpos_.push_back(m_->jnt_qposadr[id]);
    finger_act_.push_back(mj_name2id(m_, mjOBJ_ACTUATOR, (j.name + "_act").c_str()));
    finger_sign_.push_back(j.mimic_joint.empty() ? 1.0 : j.mimic_multiplier);
    finger_travel_ = j.upper > 0 ? j.upper : finger_travel_;
  }
  for (int j = 0; j < m_->njnt; ++j) {
    const int body = m_->jnt_bodyid[j];
    if (std::find_if(robot.links.begin(), robot.links.end(), [&](const LinkSpec& l) {
          return l.name == body_names_[static_cast<size_t>(body)];
        }) != robot.links.end())
      robot_dofs_.push_back(m_->jnt_dofadr[j]);
  }
  for (const auto& l : robot.links) link_body_.push_back(body_by_name_.at(l.name));
  for (const auto& b : world.bodies) scene_body_.push_back(body_by_name_.at(b.name));
  target_velocity_ = VecX::Zero(static_cast<Eigen::Index>(arm_qpos_.size()));
  return set_robot_configuration(robot.home, finger_travel_ * static_cast<double>(finger_qpos_.size()));
}

Status MujocoBackend::set_robot_configuration(const VecX& q, double opening) {
  if (!m_) return Status::error("mujoco: build() first");
  if (q.size() != static_cast<Eigen::Index>(arm_qpos_.size()))
    return Status::error("mujoco: configuration has " + std::to_string(q.size()) +
                         " values for " + std::to_string(arm_qpos_.size()) + " arm joints");
  for (size_t i = 0; i < arm_qpos_.size(); ++i) {
    d_->qpos[arm_qpos_[i]] = q[static_cast<Eigen::Index>(i)];
    d_->qvel[arm_dof_[i]] = 0;
    d_->ctrl[arm_act_[i]] = q[static_cast<Eigen::Index>(i)];
  }
  set_gripper(opening, o_.grip_force);
  const double per = finger_qpos_.empty() ? 0.0 : opening / static_cast<double>(finger_qpos_.size());
  for (size_t i = 0; i < finger_qpos_.size(); ++i) d_->qpos[finger_qpos_[i]] = per;
  target_velocity_.setZero();
  try {
    mj_forward(m_, d_);
  } catch (const std::exception& e) {
    return Status::error(e.what());
  }
  return Status::ok();
}

void MujocoBackend::apply_feedforward() {
  // Gravity and Coriolis compensation for the robot, plus the damping the joints would put
  // against the desired velocity.
  mju_zero(d_->qfrc_applied, m_->nv);
  for (int dof : robot_dofs_) d_->qfrc_applied[dof] = d_->qfrc_bias[dof];
  for (size_t i = 0; i < arm_dof_.size(); ++i)
    d_->qfrc_applied[arm_dof_[i]] +=
        m_->dof_damping[arm_dof_[i]] * target_velocity_[static_cast<Eigen::Index>(i)];
}

Status MujocoBackend::step(int n) {
  if (!m_) return Status::error("mujoco: build() first");
  const int bad_before = d_->warning[mjWARN_BADQACC].number, bad_ctrl_before = d_->warning[mjWARN_BADCTRL].number;
  try {
    for (int i = 0; i < n; ++i) {
      mj_step1(m_, d_);  // positions and velocities: fills qfrc_bias for this state
      apply_feedforward();
      mj_step2(m_, d_);
    }
  } catch (const std::exception& e) {
    return Status::error(std::string("mujoco: ") + e.what());
  }
  if (d_->warning[mjWARN_BADCTRL].number != bad_ctrl_before)  // MuJoCo zeroes such controls and goes on
    return Status::error("mujoco: a control is not finite or too large at t=" + number_text(d_->time) + " s");
  if (d_->warning[mjWARN_BADQACC].number != bad_before)
    return Status::error("mujoco: the simulation became unstable (bad accelerations) at t=" +
                         number_text(d_->time) + " s");
  for (int i = 0; i < m_->nq; ++i)
    if (!std::isfinite(d_->qpos[i])) return Status::error("mujoco: state is not finite at t=" + number_text(d_->time));
  return Status::ok();
}

double MujocoBackend::time() const { return d_ ? d_->time : 0.0; }

void MujocoBackend::set_joint_targets(const VecX& positions, const VecX& velocities) {
  for (size_t i = 0; i < arm_act_.size() && static_cast<Eigen::Index>(i) < positions.size(); ++i)
    d_->ctrl[arm_act_[i]] = positions[static_cast<Eigen::Index>(i)];
  target_velocity_.setZero();
  for (Eigen::Index i = 0; i < std::min(velocities.size(), target_velocity_.size()); ++i)
    target_velocity_[i] = velocities[i];
}

void MujocoBackend::set_gripper(double opening, double max_force) {
  if (!m_) return;
  const double per = finger_qpos_.empty() ? 0.0 : opening / static_cast<double>(finger_qpos_.size());
  for (size_t i = 0; i < finger_act_.size(); ++i) {
    const int a = finger_act_[i];
    d_->ctrl[a] = std::clamp(per, 0.0, finger_travel_);
    m_->actuator_forcerange[2 * a] = -max_force;
    m_->actuator_forcerange[2 * a + 1] = max_force;
  }
  grip_force_now_ = max_force;
}

RobotState MujocoBackend::robot_state() const {
  RobotState s;
  const auto n = static_cast<Eigen::Index>(arm_qpos_.size());
  s.arm_positions.resize(n);
  s.arm_velocities.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.arm_positions[i] = d_->qpos[arm_qpos_[static_cast<size_t>(i)]];
    s.arm_velocities[i] = d_->qvel[arm_dof_[static_cast<size_t>(i)]];
  }
  for (size_t i = 0; i < finger_qpos_.size(); ++i) s.gripper_opening += d_->qpos[finger_qpos_[i]];
  return s;
}

Pose MujocoBackend::body_pose_of(int b) const {
  Pose p = Pose::Identity();
  p.translation() = Vec3(d_->xpos[3 * b], d_->xpos[3 * b + 1], d_->xpos[3 * b + 2]);
  p.linear() = Quat(d_->xquat[4 * b], d_->xquat[4 * b + 1], d_->xquat[4 * b + 2], d_->xquat[4 * b + 3])
                   .normalized()
                   .toRotationMatrix();
  return p;
}

Result<Pose> MujocoBackend::body_pose(const std::string& name) const {
  auto it = body_by_name_.find(name);
  if (it == body_by_name_.end()) return Status::error("mujoco: no body or link named '" + name + "'");
  return body_pose_of(it->second);
}

void MujocoBackend::poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const {
  links.resize(link_body_.size());
  bodies.resize(scene_body_.size());
  for (size_t i = 0; i < link_body_.size(); ++i) links[i] = body_pose_of(link_body_[i]);
  for (size_t i = 0; i < scene_body_.size(); ++i) bodies[i] = body_pose_of(scene_body_[i]);
}

std::vector<Contact> MujocoBackend::contacts() const {
  std::vector<Contact> out;
  if (!m_) return out;
  out.reserve(static_cast<size_t>(d_->ncon));
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    Contact k;
    k.body_a = body_names_[static_cast<size_t>(m_->geom_bodyid[c.geom1])];
    k.body_b = body_names_[static_cast<size_t>(m_->geom_bodyid[c.geom2])];
    k.position = Vec3(c.pos[0], c.pos[1], c.pos[2]);
    k.normal = Vec3(c.frame[0], c.frame[1], c.frame[2]);
    k.distance = c.dist;
    mjtNum force[6];
    mj_contactForce(m_, d_, i, force);
    k.normal_force = force[0];
    out.push_back(std::move(k));
  }
  return out;
}

std::unique_ptr<SimState> MujocoBackend::save() const {
  return std::make_unique<MujocoSimState>(m_, d_, target_velocity_, grip_force_now_);
}

Status MujocoBackend::restore(const SimState& state) {
  const auto* s = dynamic_cast<const MujocoSimState*>(&state);
  if (s == nullptr) return Status::error("mujoco: restore() got a state saved by another backend");
  if (s->qpos.size() != static_cast<size_t>(m_->nq))
    return Status::error("mujoco: restore() got a state of another model");
  try {
    s->apply(m_, d_);
  } catch (const std::exception& e) {
    return Status::error(std::string("mujoco: ") + e.what());
  }
  target_velocity_ = s->target_velocity;
  for (int a : finger_act_) {
    m_->actuator_forcerange[2 * a] = -s->grip_force;
    m_->actuator_forcerange[2 * a + 1] = s->grip_force;
  }
  grip_force_now_ = s->grip_force;
  return Status::ok();
}

}  // namespace densereward
