// Measurements on an EpisodeRecord that validity checks share (header-only, for failure-mode
// plugins): how high the object went, where it ended, how much it moved.
#pragma once

#include <algorithm>
#include <cmath>
#include <optional>
#include <string_view>

#include "densereward/episode.h"

namespace densereward::checks {

// Highest rise of the object above its start between frames [from, to) (to = -1: the end).
inline double max_rise(const EpisodeRecord& r, int from = 0, int to = -1) {
  const double z0 = r.object_initial_pose.translation().z();
  const int end = to < 0 ? static_cast<int>(r.frames.size()) : std::min(to, static_cast<int>(r.frames.size()));
  double top = -1e9;
  for (int t = std::max(from, 0); t < end; ++t) top = std::max(top, r.frames[static_cast<size_t>(t)].object_pose.translation().z());
  return top - z0;
}

// Horizontal distance of the object from the centre of the container's region at the last frame.
inline double final_distance_to_container(const EpisodeRecord& r) {
  if (r.frames.empty()) return 1e9;
  return (r.frames.back().object_pose.translation() - r.container_pose * r.container_centre).head<2>().norm();
}

// How far the object moved (metres) and turned (radians) from its start by the last frame.
inline double displacement(const EpisodeRecord& r) {
  if (r.frames.empty()) return 0;
  return (r.frames.back().object_pose.translation() - r.object_initial_pose.translation()).norm();
}
inline double rotation(const EpisodeRecord& r) {
  if (r.frames.empty()) return 0;
  return Eigen::AngleAxisd(r.frames.back().object_pose.linear() * r.object_initial_pose.linear().transpose()).angle();
}

// The frame of the first event of a type, if any.
inline std::optional<int> frame_of(const EpisodeRecord& r, std::string_view type) {
  const auto e = r.events.first(type);
  if (!e) return std::nullopt;
  return e->frame;
}

// The success conditions of the paper's appendix B: the gripper touched the object, lifted it at
// least `min_lift` after the first contact, and it ends within `tolerance` of the container.
// Returns the rejection reason, or an empty string when they hold.
inline const char* unplaced_reason(const EpisodeRecord& r, double min_lift, double tolerance) {
  if (r.frames.empty()) return "empty episode";
  const auto contact = frame_of(r, events::kContact);
  if (!contact) return "no gripper-object contact";
  if (max_rise(r, *contact) < min_lift) return "object not lifted";
  if (final_distance_to_container(r) > tolerance) return "object not in container";
  return "";
}

}  // namespace densereward::checks
