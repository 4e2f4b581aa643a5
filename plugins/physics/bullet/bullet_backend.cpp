#include "bullet_backend.h"

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "backend_state.h"
#include "densereward/number_text.h"
#include "robot_tree.h"

namespace densereward {
namespace {

using multibody::JointRole;

// Robot colliders touch the scene but not each other; scene bodies touch everything (the same
// filter as the MuJoCo backend's contype/conaffinity).
constexpr int kRobotGroup = 2, kRobotMask = 1;
constexpr int kSceneGroup = 1, kSceneMask = 3;

btVector3 bt(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btTransform bt(const Pose& p) {
  const Eigen::Matrix3d r = p.linear();
  btMatrix3x3 m(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2));
  return btTransform(m, bt(Vec3(p.translation())));
}
Pose eig(const btTransform& t) {
  Pose p = Pose::Identity();
  const btMatrix3x3& m = t.getBasis();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = m[i][j];
  p.translation() = eig(t.getOrigin());
  return p;
}

// A body frame at the COM along the principal axes, and the diagonal inertia in it.
struct ComFrame {
  Pose in_body = Pose::Identity();  // the COM frame in the body (link group or scene body) frame
  Vec3 moments = Vec3::Zero();
};

// Moments below `min_moment` (massless or point-like links) are raised to it: Bullet divides by them.
ComFrame com_frame(const Inertial& in, double min_moment) {
  ComFrame f;
  const multibody::Principal p = multibody::principal_axes(in.inertia);
  f.in_body.linear() = p.axes;
  f.in_body.translation() = in.com;
  f.moments = p.moments.cwiseMax(min_moment);
  return f;
}

}  // namespace

struct BulletBackend::World {
  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btBroadphaseInterface> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> robot;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;  // by group; [0] is the base
  std::vector<int> collider_mask;
  std::vector<std::unique_ptr<btRigidBody>> bodies;  // by WorldSpec::bodies
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::vector<Pose> group_com;   // COM frame in the group frame, by group
  std::vector<Pose> body_com;    // COM frame in the body frame, by scene body
  // Names for contacts: the owner of a collision object (its user index) and, for compound
  // shapes, the name of each child (robot groups hold the collisions of several URDF links).
  std::vector<std::vector<std::string>> child_names;
  std::vector<std::string> owner_names;
  multibody::RobotTree tree;
  std::vector<int> link_group;
  std::vector<Pose> link_in_group;
  std::map<std::string, int> link_index, body_index;

  struct Joint {
    int link = -1;  // btMultiBody link index
    btMultiBodyJointMotor* motor = nullptr;
    double effort = 0.0;
    double multiplier = 1.0, offset = 0.0;  // finger target = multiplier * per-finger opening + offset
  };
  std::vector<Joint> arm, fingers;
  VecX q_target, v_target;
  double opening_target = 0.08, grip_force = 10.0;
  double dt = 0.002, time = 0.0;
  btAlignedObjectArray<btQuaternion> scratch_rot;
  btAlignedObjectArray<btVector3> scratch_pos;

  ~World() {
    if (!world) return;
    for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
    for (auto& b : bodies) world->removeRigidBody(b.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    if (robot) world->removeMultiBody(robot.get());
    constraints.clear();
    world.reset();
  }

  void update_robot_transforms() {
    robot->forwardKinematics(scratch_rot, scratch_pos);
    robot->updateCollisionObjectWorldTransforms(scratch_rot, scratch_pos);
  }

  // Starts Bullet's caches afresh: every collision object leaves the world, a new broadphase
  // replaces the old one, and the objects come back in build order. Pairs, contact manifolds and
  // their warm-start impulses are gone, and the broadphase's ids and pair order start from zero.
  void restart_caches() {
    for (auto& b : bodies) world->removeRigidBody(b.get());
    for (auto& c : colliders) world->removeCollisionObject(c.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    world->setBroadphase(broadphase.get());
    for (size_t g = 0; g < colliders.size(); ++g)
      world->addCollisionObject(colliders[g].get(), kRobotGroup, collider_mask[g]);
    for (auto& b : bodies) world->addRigidBody(b.get(), kSceneGroup, kSceneMask);
  }

  Pose group_pose(int g) const { return eig(colliders[static_cast<size_t>(g)]->getWorldTransform()) * group_com[static_cast<size_t>(g)].inverse(); }
  Pose link_pose(int l) const {
    return group_pose(link_group[static_cast<size_t>(l)]) * link_in_group[static_cast<size_t>(l)];
  }
  Pose body_pose(int b) const {
    return eig(bodies[static_cast<size_t>(b)]->getWorldTransform()) * body_com[static_cast<size_t>(b)].inverse();
  }

  void apply_commands() {
    for (size_t i = 0; i < arm.size(); ++i) {
      const Joint& j = arm[i];
      const auto k = static_cast<Eigen::Index>(i);
      j.motor->setVelocityTarget(v_target[k] + gain_arm * (q_target[k] - robot->getJointPos(j.link)), 1.0);
    }
    const double per = fingers.empty() ? 0.0 : opening_target / static_cast<double>(fingers.size());
    for (const Joint& j : fingers) {
      const double target = std::clamp(j.multiplier * per + j.offset, 0.0, tree.finger_travel);
      const double v = std::clamp(gain_finger * (target - robot->getJointPos(j.link)), -finger_speed, finger_speed);
      j.motor->setVelocityTarget(v, 1.0);
      j.motor->setMaxAppliedImpulse(grip_force * dt);
    }
  }
  double gain_arm = 60.0, gain_finger = 20.0, finger_speed = 0.2;
};

namespace {

class BulletSimState final : public SimState {
 public:
  const void* owner = nullptr;
  double time = 0.0;
  std::vector<double> q, qd;
  std::vector<btTransform> poses;
  std::vector<btVector3> lin, ang;
  VecX q_target, v_target;
  double opening = 0.0, grip_force = 0.0;
};

}  // namespace

ParamList BulletBackend::declare_params() {
  return {
      param_int("solver_iterations", 10, 1, 1000, "sequential-impulse solver iterations per step"),
      param_double("friction", 1.0, 0.0, 5.0, "sliding friction of every contact (times a body's own)"),
      param_double("rolling_friction", 1e-4, 0.0, 1.0, "rolling friction (without it a dropped sphere rolls for ever)"),
      param_double("spinning_friction", 5e-3, 0.0, 1.0, "torsional friction about the contact normal"),
      param_double("margin", 0.001, 0.0, 0.05,
                   "collision margin in metres (Bullet's default 0.04 m is thicker than a finger pad)"),
      param_double("grip_force", 10.0, 0.5, 200.0, "force limit of each finger (N)"),
      param_double("arm_gain", 60.0, 1.0, 1000.0, "arm velocity servo: commanded rad/s per rad of error"),
      param_double("finger_gain", 20.0, 1.0, 1000.0, "finger velocity servo: commanded m/s per m of error"),
      param_double("finger_speed", 0.2, 0.01, 5.0, "largest finger speed (m/s)"),
      param_double("mimic_force", 100.0, 1.0, 10000.0, "force the coupling of mimic fingers may use (N)"),
  };
}

BulletBackend::BulletBackend(const Params& p) {
  o_.solver_iterations = static_cast<int>(p.get_int("solver_iterations"));
  o_.friction = p.get_double("friction");
  o_.rolling_friction = p.get_double("rolling_friction");
  o_.spinning_friction = p.get_double("spinning_friction");
  o_.margin = p.get_double("margin");
  o_.grip_force = p.get_double("grip_force");
  o_.arm_gain = p.get_double("arm_gain");
  o_.finger_gain = p.get_double("finger_gain");
  o_.finger_speed = p.get_double("finger_speed");
  o_.mimic_impulse = p.get_double("mimic_force");
}

BulletBackend::BulletBackend(const BulletOptions& options) : o_(options) {}

BulletBackend::~BulletBackend() = default;

Status BulletBackend::build(const WorldSpec& spec) try {
  w_.reset();
  auto w = std::make_unique<World>();
  const RobotSpec& robot = spec.robot;
  Result<multibody::RobotTree> tree = multibody::make_robot_tree(robot, "bullet");
  if (!tree) return tree.status();
  w->tree = std::move(*tree);
  w->dt = spec.timestep;
  w->gain_arm = o_.arm_gain;
  w->gain_finger = o_.finger_gain;
  w->finger_speed = o_.finger_speed;
  w->grip_force = o_.grip_force;
  const multibody::RobotTree& t = w->tree;
  w->link_group = t.link_group;
  w->link_in_group = t.link_in_group;
  Result<std::map<std::string, int>> bodies = multibody::index_bodies(spec, "bullet");
  if (!bodies) return bodies.status();
  w->body_index = std::move(*bodies);
  w->link_index = w->tree.link_index;

  w->config = std::make_unique<btDefaultCollisionConfiguration>();
  w->dispatcher = std::make_unique<btCollisionDispatcher>(w->config.get());
  w->broadphase = std::make_unique<btDbvtBroadphase>();
  w->solver = std::make_unique<btMultiBodyConstraintSolver>();
  w->world = std::make_unique<btMultiBodyDynamicsWorld>(w->dispatcher.get(), w->broadphase.get(),
                                                        w->solver.get(), w->config.get());
  w->world->setGravity(bt(spec.gravity));
  w->world->getSolverInfo().m_numIterations = o_.solver_iterations;

  // Shapes: one compound per link group or scene body, children placed in its COM frame.
  auto make_shape = [&](const Geometry& g, const std::string& owner) -> Result<btCollisionShape*> {
    std::unique_ptr<btCollisionShape> s;
    switch (g.type) {
      case Geometry::Type::kBox: s = std::make_unique<btBoxShape>(bt(Vec3(g.size / 2))); break;
      case Geometry::Type::kSphere: s = std::make_unique<btSphereShape>(g.size.x()); break;
      case Geometry::Type::kCylinder:
        s = std::make_unique<btCylinderShapeZ>(btVector3(g.size.x(), g.size.x(), g.size.y() / 2));
        break;
      case Geometry::Type::kCapsule: s = std::make_unique<btCapsuleShapeZ>(g.size.x(), g.size.y()); break;
      case Geometry::Type::kMesh: {
        if (!g.mesh || g.mesh->vertices.empty())
          return Status::error("bullet: mesh of '" + owner + "' has no vertices");
        auto hull = std::make_unique<btConvexHullShape>();
        for (const auto& v : g.mesh->vertices) hull->addPoint(btVector3(v.x(), v.y(), v.z()), false);
        hull->recalcLocalAabb();
        s = std::move(hull);
        break;
      }
      case Geometry::Type::kPlane:
        return Status::error("bullet: '" + owner + "' has a plane geometry; the bullet backend takes planes "
                             "only as the single geometry of a static body");
    }
    if (g.type != Geometry::Type::kSphere && g.type != Geometry::Type::kCapsule) s->setMargin(o_.margin);
    w->shapes.push_back(std::move(s));
    return w->shapes.back().get();
  };
  auto make_compound = [&](const std::vector<Geometry>& geoms, const Pose& com_in_body, const std::string& owner,
                           const std::vector<std::string>& child_names) -> Result<btCollisionShape*> {
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(geoms.size()));
    for (const Geometry& g : geoms) {
      Result<btCollisionShape*> child = make_shape(g, owner);
      if (!child) return child.status();
      compound->addChildShape(bt(com_in_body.inverse() * g.origin), *child);
    }
    w->child_names.push_back(child_names);
    w->shapes.push_back(std::move(compound));
    return w->shapes.back().get();
  };

  // The robot: groups are btMultiBody links (group g is link g - 1; group 0 is the base).
  const size_t ng = t.groups.size();
  std::vector<ComFrame> frames(ng);
  for (size_t g = 0; g < ng; ++g) frames[g] = com_frame(t.groups[g].inertial, 1e-7);
  w->group_com.resize(ng);
  for (size_t g = 0; g < ng; ++g) w->group_com[g] = frames[g].in_body;
  const double base_mass = std::max(t.groups[0].inertial.mass, 1e-3);
  w->robot = std::make_unique<btMultiBody>(static_cast<int>(ng) - 1, base_mass, bt(frames[0].moments), true, false);
  btMultiBody* mb = w->robot.get();
  mb->setBaseWorldTransform(bt(robot.base_pose * frames[0].in_body));
  for (size_t g = 1; g < ng; ++g) {
    const multibody::Group& grp = t.groups[g];
    const JointSpec& js = robot.joints[static_cast<size_t>(grp.joint)];
    const int parent_link = w->link_index.at(js.parent);
    const size_t pg = static_cast<size_t>(grp.parent);
    const Pose joint_in_parent_group = t.link_in_group[static_cast<size_t>(parent_link)] * js.origin;
    const Pose offset_a = frames[pg].in_body.inverse() * joint_in_parent_group;  // joint frame in parent COM frame
    const Pose offset_b = frames[g].in_body.inverse();                        // link frame in this COM frame
    const Quat rot_parent_to_this(Eigen::Matrix3d(offset_b.linear() * offset_a.linear().transpose()));
    const btQuaternion q(rot_parent_to_this.x(), rot_parent_to_this.y(), rot_parent_to_this.z(), rot_parent_to_this.w());
    const btVector3 axis = bt(Vec3(offset_b.linear() * js.axis.normalized()));
    const double mass = std::max(grp.inertial.mass, 1e-3);
    const int link = static_cast<int>(g) - 1;
    const int parent = grp.parent - 1;
    if (js.type == JointSpec::Type::kPrismatic)
      mb->setupPrismatic(link, mass, bt(frames[g].moments), parent, q, axis, bt(Vec3(offset_a.translation())),
                         bt(Vec3(-offset_b.translation())), true);
    else
      mb->setupRevolute(link, mass, bt(frames[g].moments), parent, q, axis, bt(Vec3(offset_a.translation())),
                        bt(Vec3(-offset_b.translation())), true);
  }
  mb->finalizeMultiDof();
  mb->setLinearDamping(0.0);
  mb->setAngularDamping(0.0);
  mb->setHasSelfCollision(false);
  mb->setCanSleep(false);
  w->world->addMultiBody(mb);

  for (size_t g = 0; g < ng; ++g) {
    const int link = static_cast<int>(g) - 1;
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb, link);
    std::vector<std::string> child_names;
    std::vector<Geometry> geoms;
    for (size_t l = 0; l < robot.links.size(); ++l) {
      if (t.link_group[l] != static_cast<int>(g)) continue;
      for (const Geometry& c : robot.links[l].collisions) {
        Geometry placed = c;
        placed.origin = t.link_in_group[l] * c.origin;
        geoms.push_back(placed);
        child_names.push_back(robot.links[l].name);
      }
    }
    int mask = kRobotMask;
    if (geoms.empty()) {
      // A motor on a link without a collider does nothing in Bullet 3.24 (grasp notes): give such
      // a link a tiny collider that collides with nothing.
      Geometry dot;
      dot.type = Geometry::Type::kSphere;
      dot.size = Vec3(1e-3, 0, 0);
      dot.origin = frames[g].in_body;
      geoms.push_back(dot);
      child_names.push_back(t.groups[g].root_link);
      mask = 0;
    }
    Result<btCollisionShape*> shape = make_compound(geoms, frames[g].in_body, t.groups[g].root_link, child_names);
    if (!shape) return shape.status();
    col->setCollisionShape(*shape);
    col->setFriction(o_.friction);
    col->setRollingFriction(o_.rolling_friction);
    col->setSpinningFriction(o_.spinning_friction);
    col->setUserIndex(static_cast<int>(w->owner_names.size()));
    w->owner_names.push_back(t.groups[g].root_link);
    if (g == 0)
      mb->setBaseCollider(col.get());
    else
      mb->getLink(link).m_collider = col.get();
    w->collider_mask.push_back(mask);
    w->colliders.push_back(std::move(col));
  }
  for (size_t g = 0; g < ng; ++g) w->world->addCollisionObject(w->colliders[g].get(), kRobotGroup, w->collider_mask[g]);

  // Limits, motors, mimic couplings.
  std::map<std::string, int> joint_link;
  for (size_t g = 1; g < ng; ++g) joint_link[robot.joints[static_cast<size_t>(t.groups[g].joint)].name] = static_cast<int>(g) - 1;
  auto add = [&](std::unique_ptr<btMultiBodyConstraint> c) {
    w->world->addMultiBodyConstraint(c.get());
    w->constraints.push_back(std::move(c));
  };
  for (size_t g = 1; g < ng; ++g) {
    const JointSpec& js = robot.joints[static_cast<size_t>(t.groups[g].joint)];
    if (js.type == JointSpec::Type::kRevolute || js.type == JointSpec::Type::kPrismatic)
      add(std::make_unique<btMultiBodyJointLimitConstraint>(mb, static_cast<int>(g) - 1, js.lower, js.upper));
  }
  auto motor = [&](int link, double max_force) {
    auto m = std::make_unique<btMultiBodyJointMotor>(mb, link, 0.0, max_force * spec.timestep);
    m->setPositionTarget(0.0, 0.0);
    btMultiBodyJointMotor* raw = m.get();
    add(std::move(m));
    return raw;
  };
  for (int j : t.arm_joints) {
    const JointSpec& js = robot.joints[static_cast<size_t>(j)];
    World::Joint aj;
    aj.link = joint_link.at(js.name);
    aj.effort = js.effort_limit > 0 ? js.effort_limit : 50.0;
    aj.motor = motor(aj.link, aj.effort);
    w->arm.push_back(aj);
  }
  for (int j : t.finger_joints) {
    const JointSpec& js = robot.joints[static_cast<size_t>(j)];
    World::Joint fj;
    fj.link = joint_link.at(js.name);
    if (t.joint_role[static_cast<size_t>(j)] == JointRole::kMimicFinger) {
      fj.multiplier = js.mimic_multiplier;
      fj.offset = js.mimic_offset;
      auto gear = std::make_unique<btMultiBodyGearConstraint>(mb, fj.link, mb, joint_link.at(js.mimic_joint),
                                                              btVector3(0, 0, 0), btVector3(0, 0, 0),
                                                              btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
      // Bullet's gear row is v_a + ratio * v_b = 0, its position term q_a = -ratio * q_b + target.
      gear->setGearRatio(-js.mimic_multiplier);
      gear->setRelativePositionTarget(js.mimic_offset);
      gear->setErp(0.2);
      gear->setMaxAppliedImpulse(o_.mimic_impulse * spec.timestep);
      add(std::move(gear));
    }
    fj.motor = motor(fj.link, o_.grip_force);
    w->fingers.push_back(fj);
  }

  // Scene bodies.
  w->body_com.resize(spec.bodies.size());
  for (size_t b = 0; b < spec.bodies.size(); ++b) {
    const BodySpec& bs = spec.bodies[b];
    if (bs.geoms.empty()) return Status::error("bullet: body '" + bs.name + "' has no geometry");
    btCollisionShape* shape = nullptr;
    ComFrame frame;
    const bool plane = std::any_of(bs.geoms.begin(), bs.geoms.end(),
                                   [](const Geometry& g) { return g.type == Geometry::Type::kPlane; });
    if (plane) {
      if (bs.dynamic || bs.geoms.size() != 1)
        return Status::error("bullet: body '" + bs.name + "' has a plane geometry; the bullet backend takes planes "
                             "only as the single geometry of a static body");
      const Pose& o = bs.geoms[0].origin;
      const Vec3 n = o.linear() * Vec3::UnitZ();
      w->shapes.push_back(std::make_unique<btStaticPlaneShape>(bt(n), n.dot(o.translation())));
      shape = w->shapes.back().get();
      w->child_names.push_back({bs.name});
    } else {
      if (bs.dynamic) frame = com_frame(bs.inertial, 1e-7);
      Result<btCollisionShape*> s =
          make_compound(bs.geoms, frame.in_body, bs.name, std::vector<std::string>(bs.geoms.size(), bs.name));
      if (!s) return s.status();
      shape = *s;
    }
    w->body_com[b] = frame.in_body;
    const double mass = bs.dynamic ? std::max(bs.inertial.mass, 1e-3) : 0.0;
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, bs.dynamic ? bt(frame.moments) : btVector3(0, 0, 0));
    info.m_startWorldTransform = bt(bs.pose * frame.in_body);
    info.m_friction = bs.friction * o_.friction;
    info.m_rollingFriction = o_.rolling_friction;
    info.m_spinningFriction = o_.spinning_friction;
    info.m_restitution = 0.0;
    auto body = std::make_unique<btRigidBody>(info);
    if (bs.dynamic) body->setActivationState(DISABLE_DEACTIVATION);
    body->setUserIndex(static_cast<int>(w->owner_names.size()));
    w->owner_names.push_back(bs.name);
    w->world->addRigidBody(body.get(), kSceneGroup, kSceneMask);
    w->bodies.push_back(std::move(body));
  }
  w->q_target = robot.home;
  w->v_target = VecX::Zero(static_cast<Eigen::Index>(w->arm.size()));
  w_ = std::move(w);
  return set_robot_configuration(robot.home, w_->tree.finger_travel * static_cast<double>(w_->fingers.size()));
} catch (const std::exception& e) {
  w_.reset();
  return Status::error(std::string("bullet: ") + e.what());
}

Status BulletBackend::set_robot_configuration(const VecX& q, double opening) {
  if (!w_) return Status::error("bullet: build() first");
  if (q.size() != static_cast<Eigen::Index>(w_->arm.size()))
    return Status::error("bullet: configuration has " + std::to_string(q.size()) + " values for " +
                         std::to_string(w_->arm.size()) + " arm joints");
  btMultiBody* mb = w_->robot.get();
  for (int l = 0; l < mb->getNumLinks(); ++l) mb->setJointVel(l, 0.0);
  for (size_t i = 0; i < w_->arm.size(); ++i) mb->setJointPos(w_->arm[i].link, q[static_cast<Eigen::Index>(i)]);
  const double per = w_->fingers.empty() ? 0.0 : opening / static_cast<double>(w_->fingers.size());
  for (const World::Joint& f : w_->fingers)
    mb->setJointPos(f.link, std::clamp(f.multiplier * per + f.offset, 0.0, w_->tree.finger_travel));
  w_->update_robot_transforms();
  w_->q_target = q;
  w_->v_target.setZero();
  w_->opening_target = opening;
  return Status::ok();
}

Status BulletBackend::step(int n) {
  if (!w_) return Status::error("bullet: build() first");
  if (!w_->q_target.allFinite() || !w_->v_target.allFinite() || !std::isfinite(w_->opening_target) ||
      !std::isfinite(w_->grip_force))
    return Status::error("bullet: a joint or gripper command is not finite at t=" + number_text(w_->time, 6) + " s");
  try {
    for (int i = 0; i < n; ++i) {
      w_->apply_commands();
      w_->world->stepSimulation(w_->dt, 0, w_->dt);
      w_->time += w_->dt;
    }
  } catch (const std::exception& e) {
    return Status::error(std::string("bullet: ") + e.what());
  }
  btMultiBody* mb = w_->robot.get();
  for (int l = 0; l < mb->getNumLinks(); ++l)
    if (!std::isfinite(mb->getJointPos(l)) || !std::isfinite(mb->getJointVel(l)))
      return Status::error("bullet: the simulation became unstable (robot state not finite) at t=" + number_text(w_->time, 6) + " s");
  for (const auto& b : w_->bodies)
    if (!std::isfinite(b->getWorldTransform().getOrigin().length2()) || !std::isfinite(b->getLinearVelocity().length2()))
      return Status::error("bullet: the simulation became unstable (body '" +
                           w_->owner_names[static_cast<size_t>(b->getUserIndex())] + "' not finite) at t=" +
                           number_text(w_->time, 6) + " s");
  return Status::ok();
}

void BulletBackend::step_engine_only(int n) {
  for (int i = 0; i < n; ++i) w_->world->stepSimulation(w_->dt, 0, w_->dt);
}

double BulletBackend::time() const { return w_ ? w_->time : 0.0; }

void BulletBackend::set_joint_targets(const VecX& positions, const VecX& velocities) {
  if (!w_) return;
  for (Eigen::Index i = 0; i < std::min(positions.size(), w_->q_target.size()); ++i) w_->q_target[i] = positions[i];
  w_->v_target.setZero();
  for (Eigen::Index i = 0; i < std::min(velocities.size(), w_->v_target.size()); ++i) w_->v_target[i] = velocities[i];
}

void BulletBackend::set_gripper(double opening, double max_force) {
  if (!w_) return;
  w_->opening_target = opening;
  w_->grip_force = max_force;
}

RobotState BulletBackend::robot_state() const {
  if (!w_) return {};
  const World& w = *w_;
  return multibody::robot_state(
      w.arm.size(), [&](size_t i) { return w.robot->getJointPos(w.arm[i].link); },
      [&](size_t i) { return w.robot->getJointVel(w.arm[i].link); }, w.fingers.size(),
      [&](size_t k) { return w.robot->getJointPos(w.fingers[k].link); });
}

Result<Pose> BulletBackend::body_pose(const std::string& name) const {
  if (!w_) return Status::error("bullet: build() first");
  return multibody::named_pose(
      "bullet", name, w_->body_index, w_->link_index, [&](int b) { return w_->body_pose(b); },
      [&](int l) { return w_->link_pose(l); });
}

void BulletBackend::poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const {
  multibody::all_poses(
      links, w_ ? w_->link_group.size() : 0, [&](int l) { return w_->link_pose(l); }, bodies,
      w_ ? w_->bodies.size() : 0, [&](int b) { return w_->body_pose(b); });
}

std::vector<Contact> BulletBackend::contacts() const {
  std::vector<Contact> out;
  if (!w_) return out;
  btDispatcher* d = w_->world->getDispatcher();
  auto name = [&](const btCollisionObject* o, int child) -> const std::string& {
    const auto owner = static_cast<size_t>(o->getUserIndex());
    const std::vector<std::string>& kids = w_->child_names[owner];
    return child >= 0 && static_cast<size_t>(child) < kids.size() ? kids[static_cast<size_t>(child)]
                                                                   : w_->owner_names[owner];
  };
  for (int m = 0; m < d->getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d->getManifoldByIndexInternal(m);
    for (int p = 0; p < pm->getNumContacts(); ++p) {
      const btManifoldPoint& pt = pm->getContactPoint(p);
      if (pt.getDistance() > 1e-4) continue;  // Bullet keeps points up to its breaking threshold
      Contact c;
      c.body_a = name(pm->getBody0(), pt.m_index0);
      c.body_b = name(pm->getBody1(), pt.m_index1);
      c.position = 0.5 * (eig(pt.getPositionWorldOnA()) + eig(pt.getPositionWorldOnB()));
      c.normal = -eig(pt.m_normalWorldOnB);  // Bullet's normal points from B to A
      c.distance = pt.getDistance();
      c.normal_force = pt.getAppliedImpulse() / w_->dt;
      out.push_back(std::move(c));
    }
  }
  return out;
}

std::unique_ptr<SimState> BulletBackend::save() const {
  auto s = std::make_unique<BulletSimState>();
  if (!w_) return s;
  s->owner = w_.get();
  btMultiBody* mb = w_->robot.get();
  for (int l = 0; l < mb->getNumLinks(); ++l) {
    s->q.push_back(mb->getJointPos(l));
    s->qd.push_back(mb->getJointVel(l));
  }
  for (const auto& b : w_->bodies) {
    s->poses.push_back(b->getWorldTransform());
    s->lin.push_back(b->getLinearVelocity());
    s->ang.push_back(b->getAngularVelocity());
  }
  s->time = w_->time;
  s->q_target = w_->q_target;
  s->v_target = w_->v_target;
  s->opening = w_->opening_target;
  s->grip_force = w_->grip_force;
  // The continuation from here must be the one a restore() gives: the same robot transforms
  // (recomputed from the joint coordinates) and fresh contact caches.
  w_->update_robot_transforms();
  w_->restart_caches();
  return s;
}

Status BulletBackend::restore(const SimState& state) {
  const auto* s = dynamic_cast<const BulletSimState*>(&state);
  if (s == nullptr) return Status::error("bullet: restore() got a state saved by another backend");
  if (!w_ || s->owner != w_.get()) return Status::error("bullet: restore() got a state of another model");
  btMultiBody* mb = w_->robot.get();
  for (int l = 0; l < mb->getNumLinks(); ++l) {
    mb->setJointPos(l, s->q[static_cast<size_t>(l)]);
    mb->setJointVel(l, s->qd[static_cast<size_t>(l)]);
  }
  for (size_t b = 0; b < w_->bodies.size(); ++b) {
    btRigidBody& body = *w_->bodies[b];
    body.setCenterOfMassTransform(s->poses[b]);  // also the interpolation pose and world inertia
    body.setLinearVelocity(s->lin[b]);
    body.setAngularVelocity(s->ang[b]);
    body.setInterpolationLinearVelocity(s->lin[b]);
    body.setInterpolationAngularVelocity(s->ang[b]);
    body.clearForces();
  }
  w_->time = s->time;
  w_->q_target = s->q_target;
  w_->v_target = s->v_target;
  w_->opening_target = s->opening;
  w_->grip_force = s->grip_force;
  w_->update_robot_transforms();
  w_->restart_caches();
  return Status::ok();
}

}  // namespace densereward
