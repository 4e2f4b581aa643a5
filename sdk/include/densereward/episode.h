// The vocabulary of an episode: phases, events and the labelled record a run produces.
//
// Phases and events are measured from simulation state by the core (Grasp starts at the first
// gripper-object contact, Lift when the object leaves the table, Place when the end-effector enters
// `d_place` of the container's centre with the object held), never read from the plan; what each
// one means exactly, with its thresholds, is written in one place, densereward/label.h. Event types are
// strings so that an out-of-tree failure mode can add its own ("wrong_container") without an SDK
// change; the ones the core emits are listed in `events::`.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "densereward/types.h"

namespace densereward {

enum class Phase : int { kReach = 0, kGrasp = 1, kLift = 2, kMove = 3, kPlace = 4, kReturn = 5 };
inline constexpr int kPhaseCount = 6;

inline const char* phase_name(Phase p) {
  switch (p) {
    case Phase::kReach: return "reach";
    case Phase::kGrasp: return "grasp";
    case Phase::kLift: return "lift";
    case Phase::kMove: return "move";
    case Phase::kPlace: return "place";
    case Phase::kReturn: return "return";
  }
  return "unknown";
}

namespace events {
inline constexpr const char* kContact = "contact";          // first gripper-object contact
inline constexpr const char* kLiftOff = "lift_off";         // object leaves the table
inline constexpr const char* kMoveStart = "move_start";     // transport begins
inline constexpr const char* kPlaceEnter = "place_enter";   // end-effector within d_place
inline constexpr const char* kRelease = "release";          // gripper opens over the container
inline constexpr const char* kReleaseAway = "release_away"; // gripper opens away from the container
inline constexpr const char* kCollision = "collision";      // robot hits object or scene
inline constexpr const char* kCollisionEnd = "collision_end";
inline constexpr const char* kMissedGrasp = "missed_grasp"; // gripper closed on nothing
inline constexpr const char* kDrop = "drop";                // held object lost before release
inline constexpr const char* kReplan = "replan";            // a new plan replaced the current one
inline constexpr const char* kRecovered = "recovered";      // replanned execution cleared the fault
}  // namespace events

struct Event {
  std::string type;
  int frame = -1;       // index of the labelled frame at or after the event
  double time = 0.0;    // simulation time, seconds
  std::string detail;   // free text: which bodies, how far, ...
};

class EventLog {
 public:
  void add(Event e) { events_.push_back(std::move(e)); }
  [[nodiscard]] const std::vector<Event>& all() const { return events_; }
  // The first event of a type, if any.
  [[nodiscard]] std::optional<Event> first(std::string_view type) const {
    for (const Event& e : events_)
      if (e.type == type) return e;
    return std::nullopt;
  }
  [[nodiscard]] std::vector<Event> of_type(std::string_view type) const {
    std::vector<Event> out;
    for (const Event& e : events_)
      if (e.type == type) out.push_back(e);
    return out;
  }

 private:
  std::vector<Event> events_;
};

// One labelled frame. Poses are in the world frame.
struct FrameRecord {
  double time = 0.0;
  Phase phase = Phase::kReach;
  double progress = 0.0;  // phase-aware progress in [0,1] measured from sim state
  double reward = 0.0;    // label in [0,1], rounded to 3 decimals by the core
  VecX joint_positions;
  VecX joint_velocities;
  VecX action;            // the joint command applied after this frame
  Pose ee_pose = Pose::Identity();
  Pose object_pose = Pose::Identity();
  double gripper_opening = 0.0;  // metres between the fingers
  bool gripper_object_contact = false;
  bool object_table_contact = false;
  bool robot_scene_contact = false;  // any robot link touching anything but the object
};

// What a failure mode's validity check and a reward curve see of a finished episode.
struct EpisodeRecord {
  std::string instruction;
  std::string failure_mode;
  std::string source;  // the physics backend that produced it
  std::uint64_t seed = 0;
  double frame_dt = 0.05;
  std::vector<FrameRecord> frames;
  EventLog events;
  // Scene facts the checks need: initial object pose, container pose, table height.
  Pose object_initial_pose = Pose::Identity();
  Pose container_pose = Pose::Identity();
  // The horizontal centre of the container's geometry in the container's frame: zero for a container
  // centred on its origin; for an asset whose author put the origin elsewhere, the offset to the
  // middle of the region it covers. Place and "in the container" are measured to that point.
  Vec3 container_centre = Vec3::Zero();
  double table_height = 0.0;
  double object_half_height = 0.0;  // object's resting height of its centre above the table
};

}  // namespace densereward
