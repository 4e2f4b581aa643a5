// FailureMode: how an otherwise successful episode is changed, judged and labelled.
//
// Contract for a plugin author:
//  - The episode runner calls the hooks at named points of an episode. Every hook defaults to
//    "change nothing", so the `success` mode overrides none of them and a new mode overrides only
//    what it perturbs: the grasp target (miss), a segment's plan request (collision: no avoidance),
//    each control command (smooth: joint noise; fall: rotations during Move), and events (recover:
//    ask for a replan after the first collision).
//  - A mode may instead drive the arm itself (drives_arm(), an exploration source): the runner
//    then samples no grasp and plans no segment; from the settled home pose it asks next_action()
//    for end-effector actions, the MPC action space (core/mpc), until it answers nullopt. Such an
//    episode is recorded, tracked (phases, events, progress), checked and labelled like any other.
//  - All randomness comes from `EpisodeContext::rng` (seeded from the episode's seed); a hook must
//    never draw from any other source, or episodes stop being reproducible.
//  - validate() is the mode's validity check (the paper's appendix B) on the finished record: it
//    accepts, or rejects with a short reason that the statistics count ("object lifted").
//  - curve() names the default reward curve and the anchor frames it needs; the config may pair the
//    mode with another curve.
//  - One instance serves one worker; hooks are called from that worker's thread only. An instance
//    runs many episodes in turn: state a mode keeps in its members for one episode (a drawn
//    offset, a counter) is set again in on_episode_start, and validate() and curve() may read it
//    (they are called on the same instance, right after that episode's hooks).
//
// When the hooks run, in order, for one attempt (one seed):
//  1. on_episode_start, once: the scene has settled and its cameras are built; `ctx` holds the
//     poses at rest and the episode's geometry (object, container and gripper sizes).
//  2. on_grasp_selected, once per grasp candidate tried, in the sampler's order (at most
//     episode.max_candidates_tried), until one has an IK solution for its pre-grasp and grasp
//     poses that is free of collisions; the grasp the episode uses is the last one it was given.
//  3. on_plan_request, once per planned motion: Approach, Descend, Lift, Transport, Release (and
//     Return twice with episode.return_home); again for a segment replanned after kReplan, at most
//     three times per segment. Close is not planned.
//  4. on_control before every joint command (every control step, physics.control_hz), through
//     every motion and hold, including the closing of the gripper and the hold after the end.
//  5. on_event inside the control step that detected the event (densereward/label.h lists them),
//     in the order they are detected; its Reaction takes effect when the current motion stops.
//  6. validate(), once, on the finished record; then curve(), once, if it was accepted.
// A mode that drives the arm gets on_episode_start, then next_action() until it answers nullopt
// (each action's control steps calling on_control and on_event), then validate() and curve().
// Any hook may end the attempt with ctx.reject("reason"): the runner stops as soon as the hook
// returns and the attempt is rejected with that reason, counted in the statistics like the
// runner's own ("no IK for the detour"); the slot then tries its next seed.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <string_view>

#include "densereward/arm_action.h"
#include "densereward/episode.h"
#include "densereward/motion_planner.h"
#include "densereward/grasp_sampler.h"
#include "densereward/types.h"

namespace densereward {

// The motion segments of a pick-and-place, in order: six, and an optional return home.
enum class Segment : int {
  kApproach = 0,   // to the pre-grasp pose above the object
  kDescend = 1,    // down to the grasp pose
  kClose = 2,      // close the gripper
  kLift = 3,       // up with the object
  kTransport = 4,  // above the container
  kRelease = 5,    // lower and open
  kReturn = 6      // optional: back home
};

inline const char* segment_name(Segment s) {
  switch (s) {
    case Segment::kApproach: return "approach";
    case Segment::kDescend: return "descend";
    case Segment::kClose: return "close";
    case Segment::kLift: return "lift";
    case Segment::kTransport: return "transport";
    case Segment::kRelease: return "release";
    case Segment::kReturn: return "return";
  }
  return "unknown";
}

// Read access to the live episode, and the episode's own random stream.
struct EpisodeContext {
  std::uint64_t seed = 0;
  std::mt19937_64* rng = nullptr;  // the only random source a hook may use
  double time = 0.0;
  double control_dt = 0.01;
  Phase phase = Phase::kReach;
  Segment segment = Segment::kApproach;
  Pose ee_pose = Pose::Identity();
  Pose object_pose = Pose::Identity();
  VecX joint_positions;          // measured arm joints (the seed for PlanningScene::solve_ik)
  double gripper_opening = 0.0;  // measured, metres between the fingers
  double table_height = 0.0;     // z of the table top
  Pose container_pose = Pose::Identity();
  Vec3 container_centre = Vec3::Zero();  // its region's horizontal centre, in its frame (EpisodeRecord's)
  const PlanningScene* scene = nullptr;
  std::map<std::string, double> notes;  // values a mode wants recorded with the episode

  // The episode's geometry, fixed once the scene has settled: the target object's extents along
  // its own x, y and z (m) and the height of its origin above the table at rest; the container's
  // extents along its own axes; the gripper (its largest opening, and the finger pads' depth along
  // the approach and width across it, measured from the robot's finger links).
  Vec3 object_size = Vec3::Zero();
  double object_half_height = 0.0;
  Vec3 container_size = Vec3::Zero();
  GripperGeometry gripper;

  // Ends the attempt from any hook with a short, stable reason the statistics count. An empty
  // reason is refused: the attempt is then rejected as "a failure mode ended an attempt without a
  // reason", naming the hook.
  void reject(std::string reason) {
    rejected = true;
    rejection = std::move(reason);
  }
  bool rejected = false;
  std::string rejection;
};

// One control command about to be sent to the backend.
struct JointCommand {
  VecX positions;
  VecX velocities;
  double gripper_opening = 0.0;
};

// What the runner does after an event: go on; replan the current segment from the current state
// (after backing the hand off what it touched); or end the episode once the current motion is
// done, keeping the record for validate() (a failure mode ends its episode once the failure has
// been shown).
enum class Reaction { kContinue, kReplan, kEnd };

struct Verdict {
  bool accepted = true;
  std::string reason;  // why it was rejected; empty when accepted
  static Verdict accept() { return {}; }
  static Verdict reject(std::string why) { return {false, std::move(why)}; }
};

struct CurveRequest {
  std::string curve;                   // default reward-curve plugin name
  std::map<std::string, int> anchors;    // frames the curve needs, e.g. {"failure", 57}
  std::map<std::string, double> values;  // numbers the curve needs, e.g. {"scale", 0.8}

  // `curve` with the anchor "failure" at the first event of `type` (when there is one).
  static CurveRequest at_event(std::string curve, const EventLog& events, std::string_view type) {
    CurveRequest c;
    c.curve = std::move(curve);
    if (auto e = events.first(type)) c.anchors["failure"] = e->frame;
    return c;
  }
};

class FailureMode {
 public:
  static constexpr const char* kKind = "failure_mode";
  // 2: drives_arm(), next_action(); 3: EpisodeContext's geometry and reject(), arm_action.h
  static constexpr std::uint32_t kInterfaceVersion = 3;

  FailureMode() = default;
  FailureMode(const FailureMode&) = delete;
  FailureMode& operator=(const FailureMode&) = delete;
  virtual ~FailureMode() = default;

  // Called once before the episode starts.
  virtual void on_episode_start(EpisodeContext&) {}
  virtual void on_grasp_selected(EpisodeContext&, GraspCandidate& /*target*/) {}
  // Before each planned motion, with the request the runner made; change any field (the goal, the
  // collision avoidance, the limits) and the planner gets the changed request. `start` is always the
  // joints last commanded: where the previous motion ended, at its goal as this hook left it. Per segment:
  //   kApproach   start: home (or where a replan backed off to); goal: IK of the pre-grasp pose above
  //               the grasp; joint-space plan around obstacles.
  //   kDescend    start: where Approach ended; goal: IK of the grasp pose; a straight TCP line,
  //               the object ignored by collision checking.
  //   kLift       start: where the gripper closed; goal: IK of the TCP raised by `lift_height`; a line.
  //   kTransport  start: where Lift ended; goal: IK of the TCP over the container's geometric centre,
  //               the object's lowest point `transport_clearance` above the container's top, the
  //               orientation kept; joint-space plan with the object attached.
  //   kRelease    start: where Transport ended (its goal, changed or not); goal: IK of the TCP
  //               lowered straight down from there until the object's lowest
  //               point is 1 cm above the container's top; a line; the object and container ignored.
  //               The gripper then opens.
  //   kReturn     twice: up 8 cm in a line, then a joint-space plan home (with episode.return_home).
  // kClose is no motion and is not planned. A segment replanned after kReplan is asked again, from
  // where the hand backed off to. ctx.scene answers FK and IK (ee_pose, solve_ik) for new goals;
  // see `collision` (Descend's goal into the table), `recover` and sdk/examples/slip_mode's
  // `beside` (Transport's goal moved past the container).
  virtual void on_plan_request(EpisodeContext&, Segment, PlanRequest&) {}
  virtual void on_control(EpisodeContext&, JointCommand&) {}
  virtual Reaction on_event(EpisodeContext&, const Event&) { return Reaction::kContinue; }

  // True for a mode that drives the arm itself; the runner then calls next_action() (and
  // on_control, on_event) instead of planning the pick-and-place.
  [[nodiscard]] virtual bool drives_arm() const { return false; }
  // The next action from the current state (ctx: the pose, phase, time and `scene` for IK), or
  // nullopt to end the episode.
  virtual std::optional<ArmAction> next_action(EpisodeContext&) { return std::nullopt; }

  [[nodiscard]] virtual Verdict validate(const EpisodeRecord& record) const = 0;
  [[nodiscard]] virtual CurveRequest curve(const EpisodeRecord& record) const = 0;
};

}  // namespace densereward
