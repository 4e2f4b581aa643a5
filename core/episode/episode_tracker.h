// EpisodeTracker: the label's definition. Fed one state sample per control step, it detects the
// events (first contact, lift-off, transport, place, release, drop, collisions), keeps the phase
// (Reach, Grasp, Lift, Move, Place, Return) and computes the phase-aware progress in [0, 1] that
// reward curves turn into r_t. It reads nothing but the samples it is given, so it runs the same
// on any engine, and is tested on synthetic state sequences without one.
//
// What each boundary means (the thresholds are TrackerThresholds' fields):
//   Grasp  starts at the first sample with a finger link touching the object.
//   Lift   starts when, after that contact, the object is off the table, at least `lift_rise`
//          above where it rested, with a finger still on it.
//   Move   starts when the lifted object has travelled `move_travel` horizontally from where it
//          left the table.
//   Place  starts when, during Move, the TCP is within `d_place` (horizontally) of the container
//          with the object still held (within `held_radius` of the TCP, never dropped): phases
//          and progress follow the object, so a hand that arrives without it stays in Move.
//   Return starts (when the episode returns home) in the Return segment after the release.
// Events: `release` is the first sample without finger contact once the runner opened the
// gripper, with the object within `container_radius` (horizontally) of the container's centre;
// `release_away` the same moment farther from it (the object let go beside the container, its
// distance in the detail); `drop` the first sample after lift-off, before any release, with
// no finger contact and the object farther than `held_radius` from the TCP; `collision` and
// `collision_end` bracket every stretch of samples the runner marks as colliding.
#pragma once

#include <functional>
#include <string>

#include "densereward/episode.h"
#include "densereward/types.h"

namespace densereward {

struct TrackerThresholds {
  double lift_rise = 0.005;         // m above the resting position: the object has left the table
  double move_travel = 0.02;        // m travelled horizontally after lift-off: transport has begun
  double d_place = 0.06;            // m, TCP to container horizontally: Place begins
  double held_radius = 0.08;        // m, object centre to TCP: still in the hand
  double container_radius = 0.08;   // m, object centre to container centre horizontally: inside it
  double container_height = 0.12;   // m: inside the container means its centre below container z + this
  double lift_height = 0.12;        // m: a lift this high completes the Lift phase's progress
  double grasp_margin = 0.01;       // m: the gripper is closed when the opening is this below the grasp width
};

// Each phase's share of the progress: it starts at `<phase>_start` and spans `<phase>_span`
// (Reach 0-0.2, Grasp 0.2-0.3, Lift 0.3-0.45, Move 0.45-0.85, Place 0.85-1). Inside a phase:
//   Reach  the fraction of the start's TCP-to-object distance closed;
//   Grasp  half for the fingers closing from their opening at first contact to the grasp width,
//          a quarter for each finger touching;
//   Lift   the object's rise over `lift_height`;
//   Move   the fraction of the object's horizontal distance to the container (at Move's start)
//          closed;
//   Place  `lowered` of it for lowering the object from where Place began to resting in the
//          container, `released` once the gripper let go, all of it when the object is inside.
struct ProgressWeights {
  double reach_span = 0.2;
  double grasp_start = 0.2, grasp_span = 0.1;
  double lift_start = 0.3, lift_span = 0.15;
  double move_start = 0.45, move_span = 0.4;
  double place_start = 0.85, place_span = 0.15;
  double lowered = 0.8, released = 0.9, in_container = 0.1;  // shares of Place
};

// What the tracker needs to know about the episode before its first sample.
struct TrackerStart {
  Vec3 object_position = Vec3::Zero();  // where the object rests when the episode starts
  double ee_object_distance = 1.0;      // TCP to object then (m): Reach's progress is measured against it
  double object_half_height = 0.0;      // resting height of the object's centre above its support (m)
  double grasp_width = 0.0;             // width of the grasp the runner chose (m; 0 until known)
};

// One control step's state, in the world frame.
struct StateSample {
  double time = 0;
  Vec3 ee_position = Vec3::Zero();
  Vec3 object_position = Vec3::Zero();
  Vec3 container_position = Vec3::Zero();
  double gripper_opening = 0;        // measured (m)
  int finger_contacts = 0;           // finger links touching the object
  bool object_on_table = false;      // the object touches the table
  bool colliding = false;            // the robot hits the scene, or the object with its arm or a hard blow
  std::string collision_detail;      // what touches what; read only when a collision event starts
  bool releasing = false;            // the runner has opened the gripper over the container
  bool returning = false;            // the runner is in the Return segment
};

class EpisodeTracker {
 public:
  // Called for each event as it is detected, before the phase it starts is entered.
  using EventSink = std::function<void(const char* type, const std::string& detail)>;

  EpisodeTracker(TrackerThresholds thresholds, ProgressWeights weights, TrackerStart start)
      : t_(thresholds), w_(weights), start_(start) {}

  void set_grasp_width(double width) { start_.grasp_width = width; }

  // Takes the state after one control step: detects its events (in the order listed in the
  // header comment), advances the phase and recomputes the progress.
  void update(const StateSample& s, const EventSink& sink);

  [[nodiscard]] Phase phase() const { return phase_; }
  [[nodiscard]] double progress() const { return progress_; }
  [[nodiscard]] bool released() const { return seen_release_; }
  [[nodiscard]] bool lifted() const { return seen_lift_; }
  // Inside a stretch of colliding samples (a collision event raised, its end not yet).
  [[nodiscard]] bool in_collision() const { return in_collision_; }
  // Predicates of one sample.
  [[nodiscard]] bool object_held(const StateSample& s) const;
  [[nodiscard]] bool in_container(const StateSample& s) const;
  [[nodiscard]] const TrackerThresholds& thresholds() const { return t_; }

 private:
  [[nodiscard]] double progress_of(const StateSample& s) const;

  TrackerThresholds t_;
  ProgressWeights w_;
  TrackerStart start_;
  Phase phase_ = Phase::kReach;
  double progress_ = 0;
  double opening_at_contact_ = 0.08, move_distance_ = 1, place_height_ = 0;
  Eigen::Vector2d lift_xy_ = Eigen::Vector2d::Zero();
  bool seen_contact_ = false, seen_lift_ = false, seen_move_ = false, seen_place_ = false, seen_release_ = false,
       seen_drop_ = false, in_collision_ = false;
};

}  // namespace densereward
