#include "core/episode/episode_tracker.h"

#include <algorithm>

namespace densereward {
namespace {

double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double horizontal(const Vec3& a, const Vec3& b) { return (a.head<2>() - b.head<2>()).norm(); }

}  // namespace

void EpisodeTracker::update_grip(const StateSample& s) {
  // Commanded closed (narrower than the widest opening) and narrower than the fingers stand: an
  // object between open fingers can force them wider than commanded without being squeezed.
  const bool squeezing = s.gripper_command + t_.grip_squeeze < std::min(s.gripper_opening, start_.max_opening);
  const int need = std::min(2, std::max(start_.fingers, 1));
  squeeze_both_ = squeezing && s.finger_contacts >= need;
  const bool was = grip_;
  grip_ = squeeze_both_ || (grip_ && squeezing && s.finger_contacts > 0);
  const Vec3 in_hand = s.ee_orientation.conjugate() * (s.object_position - s.ee_position);
  // The fingers closing centre the object on the table: where it sits in the hand counts from when
  // it leaves the table (or when the grip began, off it).
  if (grip_ && (!was || s.object_on_table)) grip_offset_ = in_hand;
  holding_ = grip_ && !s.object_on_table && (in_hand - grip_offset_).norm() <= t_.grip_slip;
}

void EpisodeTracker::update(const StateSample& s, const EventSink& sink) {
  const Vec3& obj = s.object_position;
  update_grip(s);
  if (!seen_contact_ && s.finger_contacts > 0) {
    seen_contact_ = true;
    sink(events::kContact, "");
    phase_ = std::max(phase_, Phase::kGrasp);
  }
  if (seen_contact_ && !seen_lift_ && holding_ && obj.z() > start_.object_position.z() + t_.lift_rise) {
    seen_lift_ = true;
    lift_xy_ = obj.head<2>();
    sink(events::kLiftOff, "");
    phase_ = std::max(phase_, Phase::kLift);
  }
  if (seen_lift_ && !seen_move_ && holding_ && (obj.head<2>() - lift_xy_).norm() > t_.move_travel) {
    seen_move_ = true;
    move_distance_ = std::max(horizontal(obj, s.container_position), 1e-3);
    sink(events::kMoveStart, "");
    phase_ = std::max(phase_, Phase::kMove);
  }
  // Place follows the object: the hand over the container with the object still in it. A hand that
  // arrives without it (dropped on the way) leaves the episode in Move, its progress where the
  // object lies.
  if (seen_move_ && !seen_place_ && !seen_drop_ && holding_ &&
      horizontal(s.ee_position, s.container_position) < t_.d_place) {
    seen_place_ = true;
    place_height_ = obj.z();
    sink(events::kPlaceEnter, "");
    phase_ = std::max(phase_, Phase::kPlace);
  }
  if (s.releasing && !seen_release_ && s.finger_contacts == 0) {
    seen_release_ = true;
    const bool over = horizontal(obj, s.container_position) <= t_.container_radius;
    sink(over ? events::kRelease : events::kReleaseAway,
         over ? "" : std::to_string(horizontal(obj, s.container_position)) + " m from the container");
  }
  if (seen_lift_ && !s.releasing && !seen_drop_ && s.finger_contacts == 0 && !object_held(s)) {
    seen_drop_ = true;
    sink(events::kDrop, "");
  }
  if (s.colliding && !in_collision_) {
    in_collision_ = true;
    sink(events::kCollision, s.collision_detail);
  } else if (!s.colliding && in_collision_) {
    in_collision_ = false;
    sink(events::kCollisionEnd, "");
  }
  if (seen_release_ && s.returning) phase_ = Phase::kReturn;
  progress_ = progress_of(s);
}

bool EpisodeTracker::object_held(const StateSample& s) const {
  return (s.object_position - s.ee_position).norm() < t_.held_radius;
}

bool EpisodeTracker::in_container(const StateSample& s) const {
  const Vec3& obj = s.object_position;
  const Vec3& cont = s.container_position;
  return horizontal(obj, cont) < t_.container_radius && obj.z() < cont.z() + t_.container_height &&
         s.finger_contacts == 0;
}

double EpisodeTracker::grasp_progress(const StateSample& s) const {
  if (!seen_contact_) return w_.grasp_start;  // a phase after Grasp is only entered through contact
  const double touching = w_.finger_touch * std::min(s.finger_contacts, 2);
  return w_.grasp_start + w_.grasp_span * (touching + (squeeze_both_ ? w_.grip : 0.0));
}

double EpisodeTracker::progress_of(const StateSample& s) const {
  const Vec3& obj = s.object_position;
  const Vec3& cont = s.container_position;
  switch (phase_) {
    case Phase::kReach: {
      const double d = (s.ee_position - obj).norm();
      return w_.reach_span * clamp01(1.0 - d / std::max(start_.ee_object_distance, 1e-3));
    }
    case Phase::kGrasp:
      return grasp_progress(s);
    case Phase::kLift:
      if (!holding_) return grasp_progress(s);
      return w_.lift_start + w_.lift_span * clamp01((obj.z() - start_.object_position.z()) / t_.lift_height);
    case Phase::kMove:
      if (!holding_) return grasp_progress(s);
      return w_.move_start + w_.move_span * clamp01(1.0 - horizontal(obj, cont) / move_distance_);
    case Phase::kPlace:
    case Phase::kReturn: {
      if (seen_release_) return w_.place_start + w_.place_span * (w_.released + w_.in_container * (in_container(s) ? 1.0 : 0.0));
      // Lowered into the container, the object may rest on its floor and shift in the hand: the
      // grip alone holds it here (it was carried to get here). The hand opening on it is the
      // release under way: no grip any more, the object still between the fingers.
      if (!grip_ && !s.releasing) return grasp_progress(s);
      const double rest = cont.z() + start_.object_half_height;
      const double span = std::max(place_height_ - rest, 1e-3);
      return w_.place_start + w_.place_span * w_.lowered * clamp01((place_height_ - obj.z()) / span);
    }
  }
  return 0.0;
}

}  // namespace densereward
