// What the label measures: the definitions and thresholds behind every frame's phase, events and
// progress, for a plugin author who writes a failure mode, a curve or a validity check.
//
// The core's EpisodeTracker (core/episode/episode_tracker.h) is fed one state sample per control
// step and applies exactly the rules below; it takes its thresholds and progress shares from the
// two structs of this header, so the numbers printed here are the ones it uses. Every episode
// source measures the same way (planned episodes, modes that drive the arm, MPC's candidates, the
// RL environment), from simulation state, never from the plan.
//
// Contacts (read from the physics backend's contact list after every control step):
//  - finger contact: a finger link (the child link of a finger joint or of a joint mimicking one)
//    touches the target object. StateSample::finger_contacts counts the finger links doing so.
//  - collision: a robot link touches a scene body (table, container, distractor) where it did not
//    when the scene came to rest (the contacts present after settling are the baseline, e.g. a
//    base standing on the table); or a robot link that is not a finger touches the object (the arm,
//    the palm); or a finger pushes the object harder than episode.impact_force (40 N): a strike.
//    Consecutive colliding samples are one stretch: `collision` at its first, `collision_end` at
//    the first sample after it.
//
// A real grasp. Only the task earns progress: pushing, tipping, rolling or nudging an object
// earns at most the Reach and touch shares (ProgressWeights::touch_share(), 0.25). Three tests:
//  - squeezing: the gripper commanded at least `grip_squeeze` narrower than it measures and than
//    its widest opening (a hand commanded open grips nothing, even when an object between its
//    fingers forces them wider; nor does one commanded to where it already stands);
//  - a grip: squeezing with two finger links on the object (every finger link, for a hand with
//    one); once it has begun, one finger's contact flickering off does not end it, the last one or
//    the squeeze ending does;
//  - holding: a grip that carries the object: the object off the table and its centre, in the
//    TCP's frame, within `grip_slip` of where it sat when it left the table (or the grip began) (it moves with the hand;
//    an object that slides out, or that the fingers drag, is not held).
//
// Phases (Phase, and the integer `phase` dataset of the HDF5 layout: reach 0, grasp 1, lift 2,
// move 3, place 4, return 5). A phase never goes back.
//  - Grasp starts at the first sample with a finger contact (event `contact`).
//  - Lift starts when, after that contact, the object is held (above) and its centre at least
//    `lift_rise` above where it rested (event `lift_off`). A tipped, bumped or pushed object never
//    gives `lift_off`.
//  - Move starts when the held object has travelled `move_travel` horizontally from where it left
//    the table (event `move_start`).
//  - Place starts when, during Move, the TCP is within `d_place` (horizontally) of the container's
//    centre (the horizontal centre of its geometry, wherever its origin lies) with the object held
//    and never dropped (event `place_enter`). A hand that arrives without the object stays in Move.
//  - Return starts, with episode.return_home, in the runner's Return segment after the release.
// Events besides those:
//  - `release`: the first sample without finger contact once the gripper was opened on the lifted
//    object, the object within `container_radius` (horizontally) of the container's centre;
//    `release_away` the same moment farther from it (the distance in its detail).
//  - `drop`: the first sample after lift-off, before any release, with no finger contact and the
//    object farther than `held_radius` from the TCP.
//  - `missed_grasp`: the planned gripper closed without both fingers on the object (the runner).
//  - `replan`, `recovered`: a segment replanned after a failure mode's Reaction::kReplan, and its
//    replanned execution finished (the runner).
//  "In the container" (the last share of Place, and the `success` check) means the object within
//  `container_radius` of the container's centre horizontally, below its origin's height plus
//  `container_height`, and not touched by a finger.
//
// Progress in [0, 1] (FrameRecord::progress, the `progress` dataset): each phase owns a share,
// ProgressWeights below. Inside a phase:
//  - Reach: the fraction of the start's TCP-to-object distance closed;
//  - Grasp: `finger_touch` of it for each finger touching (two at most), `grip` more while the
//    gripper squeezes with two fingers on the object;
//  - Lift: the object's rise over `lift_height`, while it is held;
//  - Move: the fraction of the object's horizontal distance to the container (at Move's start)
//    closed, while it is held;
//  - Place: `lowered` of it for lowering the object from where Place began to resting in the
//    container while the grip lasts (it may rest on the container's floor) or the hand is opening
//    on it (the runner's release, until the fingers leave it: a slow gripper takes several
//    frames), `released` once the gripper let go, all of it when the object is inside.
//  While the object is not held in Lift or Move (dropped, let go away from the container, put
//  down), or the grip has ended in Place before the release otherwise than by opening the hand,
//  the progress is Grasp's: what the fingers touching and a grip are worth, never where the
//  object lies.
// A reward curve (reward_curve.h) turns progress and events into r_t.
//
// The HDF5 layout per episode (data/demo_N): `phase` (int8, the codes above), `progress` (float),
// `contacts` (uint8, T x 3: finger-object, object-table, robot-scene), `rewards` (r_t, 3
// decimals), and the attribute `events`: a JSON list of {"type", "frame" (the labelled frame at or
// after the event), "time" (simulated seconds), "detail" (free text: which bodies, how far)}.
#pragma once

namespace densereward {

struct TrackerThresholds {
  double lift_rise = 0.005;         // m above the resting position: the object has left the table
  double move_travel = 0.02;        // m travelled horizontally after lift-off: transport has begun
  double d_place = 0.06;            // m, TCP to container horizontally: Place begins (episode.d_place)
  double held_radius = 0.08;        // m, object centre to TCP: still in the hand
  double container_radius = 0.08;   // m, object centre to container centre horizontally: inside it
  double container_height = 0.12;   // m: inside the container means its centre below container z + this
  double lift_height = 0.12;        // m: a lift this high completes the Lift phase's progress (episode.lift_height)
  double grip_squeeze = 0.002;      // m: commanded this much narrower than measured, the gripper squeezes
  double grip_slip = 0.04;          // m: the object's centre moved this far in the hand since it left the table: not held
                                    // (measured over 12 success episodes per engine: at most 1.2 cm MuJoCo, 0.7 Bullet, 3.0 Simbody)
};

// Each phase's share of the progress: it starts at `<phase>_start` and spans `<phase>_span`
// (Reach 0-0.2, Grasp 0.2-0.3, Lift 0.3-0.45, Move 0.45-0.85, Place 0.85-1).
struct ProgressWeights {
  double reach_span = 0.2;
  double grasp_start = 0.2, grasp_span = 0.1;
  double finger_touch = 0.25, grip = 0.5;  // shares of Grasp: each finger touching (two at most), a grip
  double lift_start = 0.3, lift_span = 0.15;
  double move_start = 0.45, move_span = 0.4;
  double place_start = 0.85, place_span = 0.15;
  double lowered = 0.8, released = 0.9, in_container = 0.1;  // shares of Place
  // The most that reaching and touching earn without a grip (0.25): what a push, a tip or a roll
  // of the object can reach.
  [[nodiscard]] constexpr double touch_share() const { return grasp_start + grasp_span * 2 * finger_touch; }
};

}  // namespace densereward
