// EpisodeTracker: the label's definition. Fed one state sample per control step, it detects the
// events (first contact, lift-off, transport, place, release, drop, collisions), keeps the phase
// (Reach, Grasp, Lift, Move, Place, Return) and computes the phase-aware progress in [0, 1] that
// reward curves turn into r_t. It reads nothing but the samples it is given, so it runs the same
// on any engine, and is tested on synthetic state sequences without one.
//
// The rules it applies, its thresholds (TrackerThresholds) and the progress shares
// (ProgressWeights) are in the installed SDK, densereward/label.h, for plugin authors: change them
// there, and the behaviour digests with them (CONTRIBUTING.md).
#pragma once

#include <functional>
#include <string>

#include "densereward/episode.h"
#include "densereward/label.h"
#include "densereward/types.h"

namespace densereward {

// What the tracker needs to know about the episode before its first sample.
struct TrackerStart {
  Vec3 object_position = Vec3::Zero();  // where the object rests when the episode starts
  double ee_object_distance = 1.0;      // TCP to object then (m): Reach's progress is measured against it
  double object_half_height = 0.0;      // resting height of the object's centre above its support (m)
  int fingers = 2;                      // finger links of the hand (a grip needs two of them on the object)
  double max_opening = 0.08;            // m: the hand's widest opening (a hand commanded to it is open)
};

// One control step's state, in the world frame.
struct StateSample {
  double time = 0;
  Vec3 ee_position = Vec3::Zero();
  Quat ee_orientation = Quat::Identity();  // the TCP's: where the object sits in the hand is measured in it
  Vec3 object_position = Vec3::Zero();
  Vec3 container_position = Vec3::Zero();
  double gripper_opening = 0;        // measured (m)
  double gripper_command = 1.0;      // commanded opening (m): below the measured one, the gripper squeezes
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

  // Takes the state after one control step: detects its events (in the order listed in the
  // header comment), advances the phase and recomputes the progress.
  void update(const StateSample& s, const EventSink& sink);

  [[nodiscard]] Phase phase() const { return phase_; }
  [[nodiscard]] double progress() const { return progress_; }
  [[nodiscard]] bool released() const { return seen_release_; }
  [[nodiscard]] bool lifted() const { return seen_lift_; }
  // The last sample's grip: the gripper squeezing with two fingers on the object (one may flicker
  // off once the grip has begun); and whether that grip carries the object: off the table and
  // where it sat in the hand when the grip began (within grip_slip). label.h gives the rules.
  [[nodiscard]] bool gripping() const { return grip_; }
  [[nodiscard]] bool holding() const { return holding_; }
  // Inside a stretch of colliding samples (a collision event raised, its end not yet).
  [[nodiscard]] bool in_collision() const { return in_collision_; }
  // Predicates of one sample.
  [[nodiscard]] bool object_held(const StateSample& s) const;
  [[nodiscard]] bool in_container(const StateSample& s) const;
  [[nodiscard]] const TrackerThresholds& thresholds() const { return t_; }

 private:
  [[nodiscard]] double progress_of(const StateSample& s) const;
  // What the grasp is worth: the fingers touching, and a grip. Every phase after Grasp falls back
  // to it while the object is not held.
  [[nodiscard]] double grasp_progress(const StateSample& s) const;
  void update_grip(const StateSample& s);

  TrackerThresholds t_;
  ProgressWeights w_;
  TrackerStart start_;
  Phase phase_ = Phase::kReach;
  double progress_ = 0;
  double move_distance_ = 1, place_height_ = 0;
  Eigen::Vector2d lift_xy_ = Eigen::Vector2d::Zero();
  Vec3 grip_offset_ = Vec3::Zero();  // the object's centre in the hand frame when the grip began
  bool grip_ = false, squeeze_both_ = false, holding_ = false;
  bool seen_contact_ = false, seen_lift_ = false, seen_move_ = false, seen_place_ = false, seen_release_ = false,
       seen_drop_ = false, in_collision_ = false;
};

}  // namespace densereward
