#include "core/episode/arm_session.h"

#include <algorithm>
#include <cmath>

#include "core/common/stopwatch.h"
#include "core/episode/episode_result.h"
#include "core/scene/body_extent.h"

namespace densereward {
TrackedParts tracked_parts(const WorldSpec& world, const SceneInstance& scene, const std::string& what) {
  TrackedParts p;
  for (size_t i = 0; i < world.bodies.size(); ++i) {
    const BodySpec& b = world.bodies[i];
    if (b.name == scene.target) p.object = static_cast<int>(i);
    if (b.name == scene.container) p.container = static_cast<int>(i);
    if (b.role == BodySpec::Role::kTable) p.table = static_cast<int>(i);
  }
  if (p.object < 0 || p.container < 0) throw RunError(what + " has no target or container");
  p.container_centre = horizontal_centre(world.bodies[static_cast<size_t>(p.container)]);
  return p;
}

JointCommand ArmMotion::at(int k) const {
  const double f = static_cast<double>(k) / steps;
  return {from + f * (goal - from), (goal - from) / duration, opening};
}

ArmSession::ArmSession(const WorldFactory& factory, const EpisodeOptions& options, PhysicsBackend& physics)
    : factory_(factory), o_(options), physics_(physics) {}

void ArmSession::start(std::uint64_t seed, const std::string& object, const std::string& container,
                       const std::string& what) {
  const auto t0 = SteadyClock::now();
  world_ = object.empty() ? factory_.make(seed, scene_) : factory_.make_for(seed, object, container, scene_);
  times_.scene += seconds_since(t0);
  build_and_settle(world_.robot.home, kinematics().max_opening(), what);
  start_tracker();
}

void ArmSession::start(const EpisodeStart& from, const std::string& what) {
  world_ = from.world;
  scene_ = from.scene;
  if (from.arm.size() != static_cast<Eigen::Index>(world_.robot.arm_joints.size()))
    throw RunError(what + ": " + std::to_string(from.arm.size()) + " arm joints given for a robot of " +
                   std::to_string(world_.robot.arm_joints.size()));
  build_and_settle(from.arm, from.opening, what);
  parts_.container_centre = from.container_centre;  // the task's region, not the body's middle
  if (from.tracker)
    tracker_ = from.tracker;
  else
    start_tracker();
  time_offset_ = from.time - physics_.time();
}

// Builds world_ in the engine, places the arm at `arm` with the hand at `opening`, lets the scene
// settle with those held, reads it and takes its contacts as the baseline and its object pose as
// the rest.
void ArmSession::build_and_settle(const VecX& arm, double opening, const std::string& what) {
  parts_ = tracked_parts(world_, scene_, what);
  probe_.emplace(world_, parts_.object, parts_.table, o_.impact_force);
  const auto t0 = SteadyClock::now();
  if (Status s = physics_.build(world_); !s) throw AttemptRejected(std::string(kPhysicsBuildFailed) + s.message());
  times_.physics += seconds_since(t0);
  if (arm != world_.robot.home || opening != kinematics().max_opening())
    if (Status s = physics_.set_robot_configuration(arm, opening); !s)
      throw AttemptRejected("physics: the arm cannot be placed at the start: " + s.message());

  // Settle with the arm and the hand held, then take the scene as it rests.
  target_ = arm;
  opening_ = sent_opening_ = opening;
  releasing_ = returning_ = false;
  time_offset_ = 0;
  const double end = time() + o_.settle_time;
  while (time() < end - 1e-9) {
    command({target_, VecX::Zero(target_.size()), opening_});
    step();
  }
  read();
  probe_->set_baseline(reading_.contacts);
  rest_ = reading_.object;
}

// The tracker started at the scene as it rests (the label's Reach measured from here).
void ArmSession::start_tracker() {
  TrackerThresholds thresholds;
  thresholds.d_place = o_.d_place;
  thresholds.lift_height = o_.lift_height;
  TrackerStart start;
  start.object_position = reading_.object.translation();
  start.ee_object_distance = (reading_.ee.translation() - reading_.object.translation()).norm();
  start.object_half_height = scene_.object_half_height;
  start.fingers = probe_->finger_count();
  start.max_opening = kinematics().max_opening();
  tracker_.emplace(thresholds, ProgressWeights{}, start);
}

void ArmSession::join(const ArmSession& other) {
  world_ = other.world_;
  scene_ = other.scene_;
  parts_ = other.parts_;
  probe_ = other.probe_;
  rest_ = other.rest_;
  time_offset_ = other.time_offset_;
  const auto t0 = SteadyClock::now();
  if (Status s = physics_.build(world_); !s) throw AttemptRejected(std::string(kPhysicsBuildFailed) + s.message());
  times_.physics += seconds_since(t0);
}

void ArmSession::command(const JointCommand& c) {
  sent_opening_ = c.gripper_opening;
  physics_.set_joint_targets(c.positions, c.velocities);
  physics_.set_gripper(c.gripper_opening, o_.grip_force);
}

void ArmSession::step() {
  const auto t0 = SteadyClock::now();
  times_.steps += factory_.steps_per_control();
  if (Status s = physics_.step(factory_.steps_per_control()); !s) throw AttemptRejected("physics unstable: " + s.message());
  times_.physics += seconds_since(t0);
}

const ArmReading& ArmSession::read() {
  const auto t0 = SteadyClock::now();
  ArmReading& r = reading_;
  r.robot = physics_.robot_state();
  physics_.poses(r.links, r.bodies);
  r.ee = kinematics().ee_pose(r.robot.arm_positions);
  r.object = r.bodies[static_cast<size_t>(parts_.object)];
  for (int i = 0; i < r.robot.arm_positions.size(); ++i)
    if (!std::isfinite(r.robot.arm_positions[i])) throw AttemptRejected("physics unstable");
  if (!r.object.matrix().allFinite()) throw AttemptRejected("physics unstable: the object's pose is not finite");
  r.contacts = physics_.contacts();
  r.facts = probe_->read(r.contacts);
  times_.sampling += seconds_since(t0);
  return r;
}

StateSample ArmSession::sample() const {
  const ArmReading& r = reading_;
  StateSample s;
  s.time = time();
  s.ee_position = r.ee.translation();
  s.ee_orientation = Quat(r.ee.rotation());
  s.object_position = r.object.translation();
  s.container_position = container_pose() * parts_.container_centre;
  s.gripper_opening = r.robot.gripper_opening;
  s.gripper_command = sent_opening_;
  s.finger_contacts = r.facts.finger_contacts();
  s.object_on_table = r.facts.object_on_table;
  s.colliding = r.facts.colliding();
  if (s.colliding && !tracker_->in_collision()) s.collision_detail = probe_->collision_text(r.contacts);  // only when it starts
  s.releasing = releasing_;
  s.returning = returning_;
  return s;
}

void ArmSession::track(const EpisodeTracker::EventSink& sink) {
  const auto t0 = SteadyClock::now();
  tracker_->update(sample(), sink);
  times_.sampling += seconds_since(t0);
}

int ArmSession::steps_per_frame() const {
  return std::max(1, static_cast<int>(std::lround(1.0 / (o_.frame_hz * control_dt()))));
}

int ArmSession::control_steps(double duration) const {
  return std::max(1, static_cast<int>(std::lround(duration / control_dt())));
}

ArmMotion ArmSession::line_to(const VecX& goal, double opening, double duration) const {
  ArmMotion m;
  m.from = target_;
  m.goal = goal;
  m.opening = opening;
  m.duration = duration;
  m.steps = control_steps(duration);
  // Opening a closed hand on a lifted object is a release, not a drop.
  const double half = kinematics().max_opening() / 2;
  m.release = opening > half && !(opening_ > half) && tracker_->phase() >= Phase::kLift;
  return m;
}

VecX ArmSession::solve(const Vec3& translation, bool& reached) {
  const auto t0 = SteadyClock::now();
  // From the commanded pose: measured poses would let the arm's sag accumulate.
  Pose goal = kinematics().ee_pose(target_);
  goal.translation() += translation;
  const auto ik = kinematics().solve_ik(goal, target_);
  times_.ik += seconds_since(t0);
  reached = ik.ok;
  return ik.ok ? ik.q : target_;  // out of reach: the arm stays where it is
}

ArmMotion ArmSession::motion(const ArmAction& a) {
  if (a.toggle_gripper) {
    const bool open = opening_ > kinematics().max_opening() / 2;
    return line_to(target_, open ? 0.0 : kinematics().max_opening(), a.duration);
  }
  bool reached = false;
  const VecX goal = solve(a.translation, reached);
  return line_to(goal, opening_, a.duration);
}

ArmMotion ArmSession::motion(const Vec3& translation, bool close, double duration) {
  bool reached = false;
  const VecX goal = solve(translation, reached);
  return line_to(goal, close ? 0.0 : kinematics().max_opening(), duration);
}

void ArmSession::begin(const ArmMotion& m) {
  if (m.release) releasing_ = true;
  opening_ = m.opening;
}

void ArmSession::finish(const ArmMotion& m) {
  physics_.set_joint_targets(m.goal, VecX::Zero(m.goal.size()));
  target_ = m.goal;
}

void ArmSession::run(const ArmMotion& m, const EpisodeTracker::EventSink& sink, const std::function<void(int)>& after) {
  begin(m);
  for (int k = 1; k <= m.steps; ++k) {
    command(m.at(k));
    step();
    read();
    track(sink);
    if (after) after(k);
  }
  finish(m);
}

ArmSession::Snapshot ArmSession::save() const {
  StateStore* store = physics_.state();
  if (store == nullptr) throw ConfigError("the physics backend cannot save and restore its full state");
  return Snapshot{std::shared_ptr<const SimState>(store->save()), tracker_, target_, opening_, sent_opening_, releasing_,
                  returning_};
}

void ArmSession::restore(const Snapshot& s) {
  StateStore* store = physics_.state();
  if (store == nullptr) throw ConfigError("the physics backend cannot save and restore its full state");
  if (Status st = store->restore(*s.sim); !st) throw RunError(st.message());
  tracker_ = s.tracker;
  target_ = s.target;
  opening_ = s.opening;
  sent_opening_ = s.sent_opening;
  releasing_ = s.releasing;
  returning_ = s.returning;
  read();
}

}  // namespace densereward
