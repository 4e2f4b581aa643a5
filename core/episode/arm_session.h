// ArmSession: one arm in one scene, the part that every runner shares: the episode runner (planned
// pick-and-place, and modes that drive the arm), MPC's candidate rollouts and the RL environment.
//
// start() makes the scene of a seed (its object and container drawn by the seed, or given: MPC's and
// RL's tasks), builds it in the physics backend, lets it settle with the arm at home and the hand
// open, takes the robot-scene contacts at rest as the baseline (ContactProbe) and starts the
// EpisodeTracker, the label's definition. After that every control step is command() (joint targets
// and gripper), step() (the physics), read() (robot, poses, contacts) and track() (the tracker fed
// with sample()), and save()/restore() take all of it, the tracker included, so that MPC rolls a
// candidate out from a decision's state and comes back.
//
// What an action does is written here once (densereward/arm_action.h): motion() turns an ArmAction
// (or the RL environment's translation and gripper command) into an ArmMotion from the commanded
// state: IK from the joints last commanded, a target out of reach leaving the arm where it is, and
// opening a closed hand on a lifted object marked as a release. run() executes a motion one control
// step at a time, tracking each; a runner with hooks of its own (a failure mode's on_control, frames
// to record) steps through ArmMotion::at() itself and calls finish().
//
// Errors: what the simulation causes (a world the engine cannot build, an unstable step, a state
// that is not finite) is an AttemptRejected with a stable reason key; the episode runner rejects the
// attempt with it, MPC and RL end their episode (it is a RunError).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/common/errors.h"
#include "core/episode/contact_probe.h"
#include "core/episode/episode_options.h"
#include "core/episode/episode_start.h"
#include "core/episode/episode_tracker.h"
#include "core/scene/world_factory.h"
#include "densereward/arm_action.h"
#include "densereward/failure_mode.h"
#include "densereward/physics_backend.h"

namespace densereward {

// An attempt that cannot go on: `reason` is a stable key the statistics count ("physics unstable:
// ..."), `detail` its numbers, when there are any.
class AttemptRejected : public RunError {
 public:
  explicit AttemptRejected(std::string why, std::string numbers = "")
      : RunError(numbers.empty() ? why : why + ": " + numbers), reason(std::move(why)), detail(std::move(numbers)) {}
  std::string reason;
  std::string detail;
};

// The target's, the container's and the table's indices into world.bodies (table -1 when there is
// none), and the container geometry's horizontal centre in its frame (Place is measured to it).
struct TrackedParts {
  int object = -1, container = -1, table = -1;
  Vec3 container_centre = Vec3::Zero();
};
// Throws RunError "<what> has no target or container" when the world lacks one of them.
TrackedParts tracked_parts(const WorldSpec& world, const SceneInstance& scene, const std::string& what);

// One read of the simulation after a control step.
struct ArmReading {
  RobotState robot;
  Pose ee = Pose::Identity();      // the TCP, from the measured arm joints
  Pose object = Pose::Identity();  // the target object
  std::vector<Pose> links, bodies; // every robot link and every body (PhysicsBackend::poses)
  std::vector<Contact> contacts;
  ContactFacts facts;              // what the contacts say (ContactProbe::read)
};

// A motion: the joint-space line from the commanded joints to `goal` over `steps` control steps
// (`duration` seconds), the gripper commanded to `opening` throughout.
struct ArmMotion {
  VecX from, goal;
  double opening = 0;
  double duration = 0;
  int steps = 1;
  bool release = false;  // it opens a closed hand on a lifted object
  // The command of control step k (1..steps): the line at k / steps, its velocity as feed-forward.
  [[nodiscard]] JointCommand at(int k) const;
};

// Seconds spent, summed over the session's life.
struct SessionTimes {
  double scene = 0, physics = 0, ik = 0, sampling = 0;  // sampling: read() and track()
  long steps = 0;                                        // physics steps of the engine's timestep
};

class ArmSession {
 public:
  // `physics` must outlive the session; one session per backend.
  ArmSession(const WorldFactory& factory, const EpisodeOptions& options, PhysicsBackend& physics);

  // The scene of `seed` (object and container drawn by the seed; with `object`, those two given),
  // built, settled for episode.settle_time, read, its contacts at rest taken as the baseline, the
  // tracker started. `what` names the scene in errors ("mpc: the scene of task 'cup'").
  void start(std::uint64_t seed, const std::string& object = "", const std::string& container = "",
             const std::string& what = "the episode's scene");
  // The scene, arm and tracker given (an imported demonstration's frame: episode_start.h), built,
  // settled with the arm held at `from.arm`, read, its contacts at rest taken as the baseline; the
  // session's time() then reads from.time.
  void start(const EpisodeStart& from, const std::string& what);
  // The scene of `other`, built in this session's backend and nothing stepped: restore() a state
  // saved by `other` into it (MPC's lanes).
  void join(const ArmSession& other);

  // One control step in parts.
  void command(const JointCommand& c);
  void step();
  const ArmReading& read();
  void track(const EpisodeTracker::EventSink& sink);
  // The tracker's sample of the last read().
  [[nodiscard]] StateSample sample() const;

  // What an action does from the commanded state (see the header comment).
  ArmMotion motion(const ArmAction& action);
  // The RL environment's action: a translation and the gripper commanded closed or open.
  ArmMotion motion(const Vec3& translation, bool close, double duration);
  // Starts a motion: the gripper command becomes its opening (a release is recorded).
  void begin(const ArmMotion& m);
  // Ends it: the arm's targets held at its goal, which becomes the commanded joints.
  void finish(const ArmMotion& m);
  // begin(), then every control step tracked (events to `sink`), then finish(); `after(k)` is
  // called after control step k when given.
  void run(const ArmMotion& m, const EpisodeTracker::EventSink& sink, const std::function<void(int)>& after = {});

  // The whole state: the simulator's, the tracker's, the commanded arm and gripper. Throws
  // ConfigError from save() when the backend cannot save its state.
  struct Snapshot {
    std::shared_ptr<const SimState> sim;
    std::optional<EpisodeTracker> tracker;
    VecX target;
    double opening = 0, sent_opening = 0;
    bool releasing = false, returning = false;
  };
  [[nodiscard]] Snapshot save() const;
  void restore(const Snapshot& s);

  // The commanded state. set_opening() changes the gripper command the next command() sends;
  // set_releasing() marks the gripper opened on the lifted object over the container (the tracker's
  // release), set_returning() the runner's Return segment.
  [[nodiscard]] const VecX& target() const { return target_; }
  [[nodiscard]] double opening() const { return opening_; }
  void set_target(const VecX& q) { target_ = q; }
  void set_opening(double opening) { opening_ = opening; }
  void set_releasing(bool on) { releasing_ = on; }
  void set_returning(bool on) { returning_ = on; }
  [[nodiscard]] bool releasing() const { return releasing_; }

  [[nodiscard]] const WorldSpec& world() const { return world_; }
  [[nodiscard]] const SceneInstance& scene() const { return scene_; }
  [[nodiscard]] const TrackedParts& parts() const { return parts_; }
  [[nodiscard]] const ContactProbe& probe() const { return *probe_; }
  [[nodiscard]] const ArmReading& reading() const { return reading_; }
  [[nodiscard]] const EpisodeTracker& tracker() const { return *tracker_; }
  [[nodiscard]] EpisodeTracker& tracker() { return *tracker_; }
  [[nodiscard]] PhysicsBackend& physics() const { return physics_; }
  [[nodiscard]] const RobotKinematics& kinematics() const { return factory_.kinematics(); }
  [[nodiscard]] double time() const { return physics_.time() + time_offset_; }
  [[nodiscard]] double control_dt() const { return factory_.timestep() * factory_.steps_per_control(); }
  // Control steps between two labelled frames (episode.frame_hz), and those of a motion lasting
  // `duration` seconds (at least one).
  [[nodiscard]] int steps_per_frame() const;
  [[nodiscard]] int control_steps(double duration) const;
  // Where the object rested when the tracker started.
  [[nodiscard]] const Pose& rest_pose() const { return rest_; }
  [[nodiscard]] Pose container_pose() const { return reading_.bodies[static_cast<size_t>(parts_.container)]; }
  [[nodiscard]] const SessionTimes& times() const { return times_; }

 private:
  void build_and_settle(const VecX& arm, double opening, const std::string& what);
  void start_tracker();
  ArmMotion line_to(const VecX& goal, double opening, double duration) const;
  VecX solve(const Vec3& translation, bool& reached);

  const WorldFactory& factory_;
  const EpisodeOptions& o_;
  PhysicsBackend& physics_;
  WorldSpec world_;
  SceneInstance scene_;
  TrackedParts parts_;
  std::optional<ContactProbe> probe_;
  std::optional<EpisodeTracker> tracker_;
  ArmReading reading_;
  Pose rest_ = Pose::Identity();
  VecX target_;
  double opening_ = 0;
  double sent_opening_ = 0;  // the gripper opening the last command() sent (a hook may change the runner's)
  bool releasing_ = false, returning_ = false;
  double time_offset_ = 0;  // time() - the engine's (a start from a given state keeps its time)
  SessionTimes times_;
};

}  // namespace densereward
