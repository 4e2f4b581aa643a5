#include "simbody_backend.h"

#include <Simbody.h>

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

namespace sb = SimTK;
using multibody::JointRole;

sb::Vec3 sv(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
Vec3 ev(const sb::Vec3& v) { return {v[0], v[1], v[2]}; }
sb::Rotation srot(const Eigen::Matrix3d& r) {
  sb::Mat33 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  return sb::Rotation(m, true);
}
sb::Transform sx(const Pose& p) { return sb::Transform(srot(p.linear()), sv(Vec3(p.translation()))); }
Pose ex(const sb::Transform& x) {
  Pose p = Pose::Identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p.linear()(i, j) = x.R().asMat33()(i, j);
  p.translation() = ev(x.p());
  return p;
}

sb::MassProperties mass_properties(const Inertial& in) {
  const double m = std::max(in.mass, 1e-3);
  sb::Mat33 i;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) i(r, c) = in.inertia(r, c);
  sb::Inertia central(i);
  if (in.inertia.diagonal().minCoeff() <= 0) central = sb::Inertia(1e-7);
  return {m, sv(in.com), central.shiftFromMassCenter(-sv(in.com), m)};
}

// A closed capsule along z: two hemispheres and the tube between them, as latitude rings.
// Simbody has no capsule contact shape (its cylinder is infinite), so it is meshed here.
sb::PolygonalMesh capsule_mesh(double r, double half_length, int sides) {
  sb::PolygonalMesh mesh;
  const int rings = std::max(2, sides / 4);  // per hemisphere, excluding the poles
  const int bottom = mesh.addVertex(sb::Vec3(0, 0, -half_length - r));
  std::vector<std::vector<int>> ring_ids;
  for (int h = 0; h < 2; ++h)
    for (int k = 1; k <= rings; ++k) {
      const double a = (h == 0 ? -M_PI / 2 + M_PI / 2 * k / rings : M_PI / 2 * (k - 1) / rings);
      const double z = (h == 0 ? -half_length : half_length) + r * std::sin(a);
      std::vector<int> ids;
      for (int s = 0; s < sides; ++s) {
        const double t = 2 * M_PI * s / sides;
        ids.push_back(mesh.addVertex(sb::Vec3(r * std::cos(a) * std::cos(t), r * std::cos(a) * std::sin(t), z)));
      }
      ring_ids.push_back(ids);
    }
  const int top = mesh.addVertex(sb::Vec3(0, 0, half_length + r));
  auto face = [&](std::initializer_list<int> v) { mesh.addFace(sb::Array_<int>(v.begin(), v.end())); };
  const auto n = static_cast<size_t>(sides);
  for (size_t s = 0; s < n; ++s) face({bottom, ring_ids.front()[(s + 1) % n], ring_ids.front()[s]});
  for (size_t k = 0; k + 1 < ring_ids.size(); ++k)
    for (size_t s = 0; s < n; ++s)
      face({ring_ids[k][s], ring_ids[k][(s + 1) % n], ring_ids[k + 1][(s + 1) % n], ring_ids[k + 1][s]});
  for (size_t s = 0; s < n; ++s) face({top, ring_ids.back()[s], ring_ids.back()[(s + 1) % n]});
  return mesh;
}

struct Commands {
  VecX q_target, v_target;
  double opening = 0.08, grip_force = 10.0;
};

}  // namespace

struct SimbodyBackend::World {
  sb::MultibodySystem system;
  sb::SimbodyMatterSubsystem matter{system};
  sb::GeneralForceSubsystem forces{system};
  sb::ContactTrackerSubsystem tracker{system};
  sb::CompliantContactSubsystem contact{system, tracker};
  std::unique_ptr<sb::RungeKuttaMersonIntegrator> integ;
  std::vector<sb::MobilizedBody> groups;  // by robot group
  std::vector<sb::MobilizedBody> bodies;  // by scene body (Ground for static ones)
  std::vector<Pose> static_pose;          // by scene body (static ones)
  std::vector<bool> dynamic;
  multibody::RobotTree tree;
  std::map<std::string, int> link_index, body_index;
  struct Surface {
    sb::MobilizedBodyIndex mobod;
    int ordinal;
    std::string name;
  };
  std::vector<Surface> surfaces;
  std::vector<std::string> surface_name;  // by ContactSurfaceIndex
  struct Joint {
    int group = -1;
    double effort = 0.0, kp = 0.0, kd = 0.0;
    double multiplier = 1.0, offset = 0.0;  // fingers: target = multiplier * per-finger opening + offset
  };
  std::vector<Joint> arm, fingers;
  // Contacts that produced force in any internal step of the last step() call, by surface pair,
  // as last seen. A compliant contact at rest flickers (Hunt-Crossley damping vanishes at small
  // speeds, so a resting box hops by micrometres): the state at one instant misses contacts that
  // carry the body's weight.
  std::map<std::pair<int, int>, Contact> recent;
  Commands cmd;
  Vec3 gravity{0, 0, -9.81};
  double dt = 0.002;
  long long steps = 0;
  bool fresh = true;  // the integrator must be (re)initialised from the current state

  const sb::State& state() const { return integ->getState(); }

  void collect_contacts() {
    const sb::State& s = state();
    const sb::ContactSnapshot& snap = tracker.getActiveContacts(s);
    const int n = contact.getNumContactForces(s);
    for (int i = 0; i < n; ++i) {
      const sb::ContactForce& f = contact.getContactForce(s, i);
      const sb::Contact& c = snap.getContactById(f.getContactId());
      const int a = c.getSurface1(), b = c.getSurface2();
      Contact k;
      k.body_a = surface_name[static_cast<size_t>(a)];
      k.body_b = surface_name[static_cast<size_t>(b)];
      k.position = ev(f.getContactPoint());
      const Vec3 force = ev(f.getForceOnSurface2()[1]);
      // Simbody reports the resultant (normal and friction together): its size and direction
      // stand for the normal force and normal, which they are for a contact that does not slide.
      k.normal_force = force.norm();
      if (k.normal_force > 0) k.normal = force / k.normal_force;  // on b, away from a
      recent[{a, b}] = std::move(k);
    }
  }
  double q(int group) const { return groups[static_cast<size_t>(group)].getOneQ(state(), 0); }
  double u(int group) const { return groups[static_cast<size_t>(group)].getOneU(state(), 0); }
  // The world pose of robot link l (a member of a rigid group) and of scene body b in state s.
  Pose link_pose(const sb::State& s, int l) const {
    const auto k = static_cast<size_t>(l);
    return ex(groups[static_cast<size_t>(tree.link_group[k])].getBodyTransform(s)) * tree.link_in_group[k];
  }
  Pose body_pose(const sb::State& s, int b) const {
    const auto k = static_cast<size_t>(b);
    return dynamic[k] ? ex(bodies[k].getBodyTransform(s)) : static_pose[k];
  }
};

namespace {

// Arm: torque-limited PD servo on each joint plus gravity compensation of the whole robot (the
// MuJoCo backend's drive); fingers: force-limited PD servo. Reads the commands in force.
class Servo final : public sb::Force::Custom::Implementation {
 public:
  explicit Servo(const SimbodyBackend::World& w) : w_(w) {}

  void calcForce(const sb::State& s, sb::Vector_<sb::SpatialVec>&, sb::Vector_<sb::Vec3>&,
                 sb::Vector& mobility_forces) const override {
    const sb::SimbodyMatterSubsystem& matter = w_.matter;
    sb::Vector_<sb::SpatialVec> weight(matter.getNumBodies(), sb::SpatialVec(sb::Vec3(0), sb::Vec3(0)));
    const sb::Vec3 g = sv(w_.gravity);
    for (const sb::MobilizedBody& m : w_.groups) {
      const sb::Vec3 com = m.getBodyTransform(s).R() * m.getBodyMassCenterStation(s);
      const sb::Vec3 f = m.getBodyMass(s) * g;
      weight[m.getMobilizedBodyIndex()] = sb::SpatialVec(com % f, f);
    }
    sb::Vector generalized;
    matter.multiplyBySystemJacobianTranspose(s, weight, generalized);
    auto apply = [&](int group, double tau) {
      const sb::MobilizedBody& m = w_.groups[static_cast<size_t>(group)];
      const double comp = -generalized[m.getFirstUIndex(s)];
      m.applyOneMobilityForce(s, 0, tau + comp, mobility_forces);
    };
    for (size_t i = 0; i < w_.arm.size(); ++i) {
      const SimbodyBackend::World::Joint& j = w_.arm[i];
      const sb::MobilizedBody& m = w_.groups[static_cast<size_t>(j.group)];
      const auto k = static_cast<Eigen::Index>(i);
      const double tau = j.kp * (w_.cmd.q_target[k] - m.getOneQ(s, 0)) + j.kd * (w_.cmd.v_target[k] - m.getOneU(s, 0));
      apply(j.group, std::clamp(tau, -j.effort, j.effort));
    }
    const double per = w_.fingers.empty() ? 0.0 : w_.cmd.opening / static_cast<double>(w_.fingers.size());
    for (const SimbodyBackend::World::Joint& j : w_.fingers) {
      const sb::MobilizedBody& m = w_.groups[static_cast<size_t>(j.group)];
      const double target = std::clamp(j.multiplier * per + j.offset, 0.0, w_.tree.finger_travel);
      const double f = j.kp * (target - m.getOneQ(s, 0)) - j.kd * m.getOneU(s, 0);
      apply(j.group, std::clamp(f, -w_.cmd.grip_force, w_.cmd.grip_force));
    }
  }
  sb::Real calcPotentialEnergy(const sb::State&) const override { return 0; }
  bool dependsOnlyOnPositions() const override { return false; }

 private:
  const SimbodyBackend::World& w_;
};

class SimbodySimState final : public SimState {
 public:
  const void* owner = nullptr;
  sb::State state;
  Commands cmd;
  long long steps = 0;
  std::map<std::pair<int, int>, Contact> recent;
};

}  // namespace

ParamList SimbodyBackend::declare_params() {
  return {
      param_double("accuracy", 1e-3, 1e-8, 0.1, "integrator accuracy (Runge-Kutta-Merson, relative)"),
      param_double("stiffness", 1e7, 1e4, 1e10, "contact material stiffness (Pa)"),
      param_double("dissipation", 1.0, 0.0, 100.0, "contact dissipation, Hunt-Crossley (s/m)"),
      param_double("friction", 1.0, 0.0, 5.0, "static and dynamic friction coefficient (times a body's own)"),
      param_double("transition_velocity", 0.01, 1e-5, 1.0,
                   "Stribeck transition velocity (m/s): lower holds objects with less creep but integrates slower"),
      param_double("thickness", 0.002, 1e-4, 0.05, "elastic-foundation layer thickness of meshes (m)"),
      param_double("mesh_edge", 0.008, 0.001, 0.1, "edge length of the meshes made for boxes, cylinders and capsules (m)"),
      param_double("grip_force", 10.0, 0.5, 200.0, "force limit of each finger (N)"),
      param_double("stiffness_per_effort", 40.0, 1.0, 1000.0,
                   "arm position gain per unit of the joint's effort limit (1/rad)"),
  };
}

SimbodyBackend::SimbodyBackend(const Params& p) {
  o_.accuracy = p.get_double("accuracy");
  o_.stiffness = p.get_double("stiffness");
  o_.dissipation = p.get_double("dissipation");
  o_.friction = p.get_double("friction");
  o_.transition_velocity = p.get_double("transition_velocity");
  o_.thickness = p.get_double("thickness");
  o_.mesh_edge = p.get_double("mesh_edge");
  o_.grip_force = p.get_double("grip_force");
  o_.stiffness_per_effort = p.get_double("stiffness_per_effort");
}

SimbodyBackend::SimbodyBackend(const SimbodyOptions& options) : o_(options) {}

SimbodyBackend::~SimbodyBackend() = default;

Status SimbodyBackend::build(const WorldSpec& spec) try {
  w_.reset();
  auto w = std::make_unique<World>();
  const RobotSpec& robot = spec.robot;
  Result<multibody::RobotTree> tree = multibody::make_robot_tree(robot, "simbody");
  if (!tree) return tree.status();
  w->tree = std::move(*tree);
  const multibody::RobotTree& t = w->tree;
  w->dt = spec.timestep;
  w->gravity = spec.gravity;
  Result<std::map<std::string, int>> bodies = multibody::index_bodies(spec, "simbody");
  if (!bodies) return bodies.status();
  w->body_index = std::move(*bodies);
  w->link_index = w->tree.link_index;
  sb::Force::UniformGravity(w->forces, w->matter, sv(spec.gravity));
  w->contact.setTransitionVelocity(o_.transition_velocity);

  // Contact geometry. Spheres and planes are Simbody shapes; everything else a closed mesh.
  const double edge = o_.mesh_edge;
  auto geometry = [&](const Geometry& g, const std::string& owner) -> Result<sb::ContactGeometry> {
    switch (g.type) {
      case Geometry::Type::kSphere: return sb::ContactGeometry(sb::ContactGeometry::Sphere(g.size.x()));
      case Geometry::Type::kPlane: return sb::ContactGeometry(sb::ContactGeometry::HalfSpace());
      case Geometry::Type::kBox: {
        const double longest = g.size.maxCoeff();
        const int res = std::clamp(static_cast<int>(std::ceil(longest / edge)) - 1, 0, 16);
        return sb::ContactGeometry(sb::ContactGeometry::TriangleMesh(sb::PolygonalMesh::createBrickMesh(sv(Vec3(g.size / 2)), res)));
      }
      case Geometry::Type::kCylinder: {
        int res = 0;
        while (res < 4 && 6 * (1 << res) * edge < 2 * M_PI * g.size.x()) ++res;
        return sb::ContactGeometry(sb::ContactGeometry::TriangleMesh(
            sb::PolygonalMesh::createCylinderMesh(sb::UnitVec3(sb::ZAxis), g.size.x(), g.size.y() / 2, res)));
      }
      case Geometry::Type::kCapsule: {
        const int sides = std::clamp(static_cast<int>(std::ceil(2 * M_PI * g.size.x() / edge)), 8, 48);
        return sb::ContactGeometry(sb::ContactGeometry::TriangleMesh(capsule_mesh(g.size.x(), g.size.y() / 2, sides)));
      }
      case Geometry::Type::kMesh: {
        if (!g.mesh || g.mesh->faces.empty())
          return Status::error("simbody: the mesh of '" + owner + "' has no faces");
        sb::PolygonalMesh mesh;
        for (const auto& v : g.mesh->vertices) mesh.addVertex(sb::Vec3(v.x(), v.y(), v.z()));
        for (const auto& f : g.mesh->faces) mesh.addFace(sb::Array_<int>{f.x(), f.y(), f.z()});
        try {
          return sb::ContactGeometry(sb::ContactGeometry::TriangleMesh(mesh));
        } catch (const std::exception& e) {
          return Status::error("simbody: the mesh of '" + owner + "' (" + g.mesh->source +
                               ") cannot be a contact surface: Simbody's elastic foundation needs a closed "
                               "manifold mesh (" + e.what() + ")");
        }
      }
    }
    return Status::error("simbody: unknown geometry type of '" + owner + "'");
  };
  auto surface = [&](const Geometry& g, const std::string& owner, double friction) -> Result<sb::ContactSurface> {
    Result<sb::ContactGeometry> geo = geometry(g, owner);
    if (!geo) return geo.status();
    const double mu = o_.friction * friction;  // static and dynamic; no viscous friction
    return sb::ContactSurface(*geo, sb::ContactMaterial(o_.stiffness, o_.dissipation, mu, mu, 0.0), o_.thickness);
  };
  // A HalfSpace occupies its local x > 0: turn it so that it fills z < 0 of the plane's frame.
  const Pose halfspace_turn(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY()));

  // The robot: one mobilized body per group, all in one clique (links do not touch each other).
  const sb::ContactCliqueId robot_clique = sb::ContactSurface::createNewContactClique();
  const sb::ContactCliqueId static_clique = sb::ContactSurface::createNewContactClique();
  const size_t ng = t.groups.size();
  for (size_t g = 0; g < ng; ++g) {
    const multibody::Group& grp = t.groups[g];
    sb::Body::Rigid body(mass_properties(grp.inertial));
    std::vector<std::pair<int, std::string>> ordinals;
    for (size_t l = 0; l < robot.links.size(); ++l) {
      if (t.link_group[l] != static_cast<int>(g)) continue;
      for (const Geometry& c : robot.links[l].collisions) {
        if (c.type == Geometry::Type::kPlane)
          return Status::error("simbody: link '" + robot.links[l].name + "' has a plane geometry");
        Result<sb::ContactSurface> s = surface(c, robot.links[l].name, 1.0);
        if (!s) return s.status();
        s->joinClique(robot_clique);
        if (g == 0) s->joinClique(static_clique);  // the base is welded to the world, like the table
        ordinals.emplace_back(body.addContactSurface(sx(t.link_in_group[l] * c.origin), *s), robot.links[l].name);
      }
    }
    sb::MobilizedBody mobod;
    if (g == 0) {
      mobod = sb::MobilizedBody::Weld(w->matter.updGround(), sx(robot.base_pose), body, sb::Transform());
    } else {
      const JointSpec& js = robot.joints[static_cast<size_t>(grp.joint)];
      const Pose joint_in_parent = t.link_in_group[static_cast<size_t>(w->link_index.at(js.parent))] * js.origin;
      const bool slider = js.type == JointSpec::Type::kPrismatic;
      // Pins turn about their frames' z axis, sliders move along x: align that axis with the joint's.
      const sb::Rotation align(sb::UnitVec3(sv(js.axis)), slider ? sb::CoordinateAxis(sb::XAxis) : sb::CoordinateAxis(sb::ZAxis));
      const sb::Transform x_pf(sx(joint_in_parent).R() * align, sv(Vec3(joint_in_parent.translation())));
      const sb::Transform x_bm(align, sb::Vec3(0));
      sb::MobilizedBody& parent = w->groups[static_cast<size_t>(grp.parent)];
      if (slider)
        mobod = sb::MobilizedBody::Slider(parent, x_pf, body, x_bm);
      else
        mobod = sb::MobilizedBody::Pin(parent, x_pf, body, x_bm);
    }
    for (const auto& [ordinal, name] : ordinals) w->surfaces.push_back({mobod.getMobilizedBodyIndex(), ordinal, name});
    w->groups.push_back(mobod);
  }

  // Scene bodies: free bodies, or surfaces on Ground. Wide static boxes (the table, the floor)
  // are half-spaces at their top face: Simbody's box shape touches half-spaces only, and a
  // table-sized mesh would make every resting contact a costly mesh-mesh elastic foundation.
  for (size_t b = 0; b < spec.bodies.size(); ++b) {
    const BodySpec& bs = spec.bodies[b];
    if (bs.geoms.empty()) return Status::error("simbody: body '" + bs.name + "' has no geometry");
    w->dynamic.push_back(bs.dynamic);
    w->static_pose.push_back(bs.pose);
    if (!bs.dynamic) {
      sb::Body& ground = w->matter.updGround().updBody();
      for (const Geometry& g : bs.geoms) {
        Geometry shape = g;
        Pose where = bs.pose * g.origin;
        const bool wide_box = g.type == Geometry::Type::kBox && g.size.x() > 0.5 && g.size.y() > 0.5;
        if (wide_box) {
          shape.type = Geometry::Type::kPlane;
          where = where * Pose(Eigen::Translation3d(0, 0, g.size.z() / 2));
        }
        if (shape.type == Geometry::Type::kPlane) where = where * halfspace_turn;
        Result<sb::ContactSurface> s = surface(shape, bs.name, bs.friction);
        if (!s) return s.status();
        s->joinClique(static_clique);
        w->surfaces.push_back({sb::GroundIndex, ground.addContactSurface(sx(where), *s), bs.name});
      }
      w->bodies.push_back(w->matter.updGround());
      continue;
    }
    sb::Body::Rigid body(mass_properties(bs.inertial));
    std::vector<int> ordinals;
    for (const Geometry& g : bs.geoms) {
      if (g.type == Geometry::Type::kPlane)
        return Status::error("simbody: body '" + bs.name + "' is dynamic but has a plane geometry");
      Result<sb::ContactSurface> s = surface(g, bs.name, bs.friction);
      if (!s) return s.status();
      ordinals.push_back(body.addContactSurface(sx(g.origin), *s));
    }
    sb::MobilizedBody::Free mobod(w->matter.updGround(), sb::Transform(), body, sb::Transform());
    for (int o : ordinals) w->surfaces.push_back({mobod.getMobilizedBodyIndex(), o, bs.name});
    w->bodies.push_back(mobod);
  }

  // Drives and limit stops.
  std::map<std::string, int> joint_group;
  for (size_t g = 1; g < ng; ++g) joint_group[robot.joints[static_cast<size_t>(t.groups[g].joint)].name] = static_cast<int>(g);
  for (size_t g = 1; g < ng; ++g) {
    const JointSpec& js = robot.joints[static_cast<size_t>(t.groups[g].joint)];
    if (js.type == JointSpec::Type::kContinuous) continue;
    const bool finger = js.type == JointSpec::Type::kPrismatic;
    sb::Force::MobilityLinearStop(w->forces, w->groups[g], sb::MobilizerQIndex(0), finger ? 1e5 : 1e4, 1.0,
                                  js.lower, js.upper);
  }
  sb::Force::Custom(w->forces, new Servo(*w));
  w->system.realizeTopology();
  sb::State state = w->system.getDefaultState();
  w->system.realizeModel(state);
  w->system.realize(state, sb::Stage::Position);

  // Arm gains: stiffness from the effort limit (as on MuJoCo), damping critical for the joint's
  // own inertia at home, so the servo is as stiff as the other engines' and stable.
  for (int j : t.finger_joints) {
    const JointSpec& js = robot.joints[static_cast<size_t>(j)];
    World::Joint fj;
    fj.group = joint_group.at(js.name);
    fj.kp = 1000.0;
    fj.kd = 5.0;
    if (t.joint_role[static_cast<size_t>(j)] == JointRole::kMimicFinger) {
      fj.multiplier = js.mimic_multiplier;
      fj.offset = js.mimic_offset;
    }
    w->fingers.push_back(fj);
  }
  w->cmd.q_target = robot.home;
  w->cmd.v_target = VecX::Zero(static_cast<Eigen::Index>(t.arm_joints.size()));
  w->cmd.grip_force = o_.grip_force;
  for (size_t b = 0; b < spec.bodies.size(); ++b)
    if (spec.bodies[b].dynamic) w->bodies[b].setQToFitTransform(state, sx(spec.bodies[b].pose));
  w->integ = std::make_unique<sb::RungeKuttaMersonIntegrator>(w->system);
  w->integ->setAccuracy(o_.accuracy);
  w->integ->setAllowInterpolation(false);
  w->integ->setReturnEveryInternalStep(true);  // to see the contacts of every internal step
  w->integ->initialize(state);
  for (int j : t.arm_joints) {
    const JointSpec& js = robot.joints[static_cast<size_t>(j)];
    World::Joint aj;
    aj.group = joint_group.at(js.name);
    aj.effort = js.effort_limit > 0 ? js.effort_limit : 50.0;
    aj.kp = o_.stiffness_per_effort * aj.effort;
    w->arm.push_back(aj);
  }
  w->surface_name.assign(static_cast<size_t>(w->tracker.getNumSurfaces()), "");
  for (const World::Surface& s : w->surfaces)
    w->surface_name[static_cast<size_t>(w->tracker.getContactSurfaceIndex(s.mobod, s.ordinal))] = s.name;
  w_ = std::move(w);
  if (Status st = set_robot_configuration(robot.home, t.finger_travel * static_cast<double>(w_->fingers.size())); !st)
    return st;
  // Critical damping needs each joint's inertia: the diagonal of the mass matrix at home.
  sb::Matrix mass;
  w_->matter.calcM(w_->state(), mass);
  for (World::Joint& aj : w_->arm) {
    const int u = w_->groups[static_cast<size_t>(aj.group)].getFirstUIndex(w_->state());
    aj.kd = 2.0 * std::sqrt(aj.kp * mass(u, u));
  }
  return Status::ok();
} catch (const std::exception& e) {
  w_.reset();
  return Status::error(std::string("simbody: ") + e.what());
}

Status SimbodyBackend::set_robot_configuration(const VecX& q, double opening) try {
  if (!w_) return Status::error("simbody: build() first");
  if (q.size() != static_cast<Eigen::Index>(w_->arm.size()))
    return Status::error("simbody: configuration has " + std::to_string(q.size()) + " values for " +
                         std::to_string(w_->arm.size()) + " arm joints");
  sb::State s = w_->state();
  for (size_t g = 1; g < w_->groups.size(); ++g) w_->groups[g].setOneU(s, 0, 0.0);
  for (size_t i = 0; i < w_->arm.size(); ++i) w_->groups[static_cast<size_t>(w_->arm[i].group)].setOneQ(s, 0, q[static_cast<Eigen::Index>(i)]);
  const double per = w_->fingers.empty() ? 0.0 : opening / static_cast<double>(w_->fingers.size());
  for (const World::Joint& f : w_->fingers)
    w_->groups[static_cast<size_t>(f.group)].setOneQ(s, 0, std::clamp(f.multiplier * per + f.offset, 0.0, w_->tree.finger_travel));
  w_->cmd.q_target = q;
  w_->cmd.v_target.setZero();
  w_->cmd.opening = opening;
  w_->system.realize(s, sb::Stage::Position);
  w_->integ->initialize(s);
  w_->recent.clear();
  w_->collect_contacts();
  return Status::ok();
} catch (const std::exception& e) {
  return Status::error(std::string("simbody: ") + e.what());
}

Status SimbodyBackend::step(int n) {
  if (!w_) return Status::error("simbody: build() first");
  if (!w_->cmd.q_target.allFinite() || !w_->cmd.v_target.allFinite() || !std::isfinite(w_->cmd.opening) ||
      !std::isfinite(w_->cmd.grip_force))
    return Status::error("simbody: a joint or gripper command is not finite at t=" + number_text(time(), 6) + " s");
  try {
    // The commands may have changed since the last step: the integrator's cached derivatives
    // were computed with the old ones.
    w_->integ->reinitialize(sb::Stage::Dynamics, false);
    const long long end = w_->steps + n;
    const double t_end = static_cast<double>(end) * w_->dt;
    w_->recent.clear();
    while (w_->integ->getTime() < t_end) {
      const sb::Integrator::SuccessfulStepStatus st = w_->integ->stepTo(t_end);
      if (st == sb::Integrator::EndOfSimulation)
        return Status::error("simbody: the integrator ended the simulation at t=" + number_text(w_->integ->getTime(), 6) + " s");
      w_->collect_contacts();
    }
    w_->steps = end;
  } catch (const std::exception& e) {
    return Status::error("simbody: the simulation failed at t=" + number_text(w_->integ->getTime(), 6) + " s: " + e.what());
  }
  const sb::State& s = w_->state();
  for (int i = 0; i < s.getNQ(); ++i)
    if (!std::isfinite(s.getQ()[i]))
      return Status::error("simbody: the simulation became unstable (state not finite) at t=" + number_text(time(), 6) + " s");
  return Status::ok();
}

void SimbodyBackend::step_engine_only(int n) {
  const double t_end = w_->integ->getTime() + n * w_->dt;
  while (w_->integ->getTime() < t_end) w_->integ->stepTo(t_end);
  w_->steps += n;
}

double SimbodyBackend::time() const { return w_ ? static_cast<double>(w_->steps) * w_->dt : 0.0; }

void SimbodyBackend::set_joint_targets(const VecX& positions, const VecX& velocities) {
  if (!w_) return;
  for (Eigen::Index i = 0; i < std::min(positions.size(), w_->cmd.q_target.size()); ++i) w_->cmd.q_target[i] = positions[i];
  w_->cmd.v_target.setZero();
  for (Eigen::Index i = 0; i < std::min(velocities.size(), w_->cmd.v_target.size()); ++i) w_->cmd.v_target[i] = velocities[i];
}

void SimbodyBackend::set_gripper(double opening, double max_force) {
  if (!w_) return;
  w_->cmd.opening = opening;
  w_->cmd.grip_force = max_force;
}

RobotState SimbodyBackend::robot_state() const {
  if (!w_) return {};
  const World& w = *w_;
  return multibody::robot_state(
      w.arm.size(), [&](size_t i) { return w.q(w.arm[i].group); }, [&](size_t i) { return w.u(w.arm[i].group); },
      w.fingers.size(), [&](size_t k) { return w.q(w.fingers[k].group); });
}

Result<Pose> SimbodyBackend::body_pose(const std::string& name) const {
  if (!w_) return Status::error("simbody: build() first");
  const sb::State& s = w_->state();
  return multibody::named_pose(
      "simbody", name, w_->body_index, w_->link_index, [&](int b) { return w_->body_pose(s, b); },
      [&](int l) { return w_->link_pose(s, l); });
}

void SimbodyBackend::poses(std::vector<Pose>& links, std::vector<Pose>& bodies) const {
  if (!w_) {
    links.clear();
    bodies.clear();
    return;
  }
  const sb::State& s = w_->state();
  multibody::all_poses(
      links, w_->tree.link_group.size(), [&](int l) { return w_->link_pose(s, l); }, bodies, w_->bodies.size(),
      [&](int b) { return w_->body_pose(s, b); });
}

std::vector<Contact> SimbodyBackend::contacts() const {
  std::vector<Contact> out;
  if (!w_) return out;
  out.reserve(w_->recent.size());
  for (const auto& [pair, c] : w_->recent) out.push_back(c);
  return out;
}

std::unique_ptr<SimState> SimbodyBackend::save() const {
  auto s = std::make_unique<SimbodySimState>();
  if (!w_) return s;
  s->owner = w_.get();
  s->state = w_->state();
  s->cmd = w_->cmd;
  s->steps = w_->steps;
  s->recent = w_->recent;
  // The continuation from here must be the one a restore() gives: a fresh integrator.
  w_->integ->initialize(s->state);
  return s;
}

Status SimbodyBackend::restore(const SimState& state) try {
  const auto* s = dynamic_cast<const SimbodySimState*>(&state);
  if (s == nullptr) return Status::error("simbody: restore() got a state saved by another backend");
  if (!w_ || s->owner != w_.get()) return Status::error("simbody: restore() got a state of another model");
  w_->cmd = s->cmd;
  w_->steps = s->steps;
  w_->integ->initialize(s->state);
  w_->recent = s->recent;
  return Status::ok();
} catch (const std::exception& e) {
  return Status::error(std::string("simbody: ") + e.what());
}

}  // namespace densereward
