#include "core/episode/episode_options.h"

#include <cmath>

#include "core/common/errors.h"
#include "densereward/number_text.h"

namespace densereward {

const OptionTable<EpisodeOptions>& episode_table() {
  using O = EpisodeOptions;
  static const OptionTable<O> table =
      OptionTable<O>("episode", "how an episode is executed and labelled")
          .number("frame_hz", &O::frame_hz, 1.0, 200.0, "labelled frames per second")
          .number("d_place", &O::d_place, 0.005, 1.0,
                  "Place starts when the TCP is this close (horizontally) to the container (m)")
          .number("pregrasp_distance", &O::pregrasp_distance, 0.02, 0.5, "approach stand-off along the grasp axis (m)")
          .number("lift_height", &O::lift_height, 0.02, 0.5, "lift of the object after the grasp (m)")
          .number("transport_clearance", &O::transport_clearance, 0.0, 0.5,
                  "object bottom above the container rim while moving (m)")
          .number("grip_force", &O::grip_force, 0.5, 200.0, "finger force (N)")
          .number("close_time", &O::close_time, 0.05, 5.0, "time given to the gripper to close (s)")
          .number("settle_time", &O::settle_time, 0.0, 5.0, "objects settle this long before the episode (s)")
          .flag("return_home", &O::return_home, "end with a return to the home pose")
          .integer("grasp_views", &O::grasp_views, 2, 8, "RGB-D views fused for grasp sampling")
          .integer("grasp_view_size", &O::grasp_view_size, 32, 1024, "size of those views (px)")
          .number("collision_padding", &O::collision_padding, 0.0, 0.05, "scene inflation for planning (m)")
          .integer("max_candidates_tried", &O::max_candidates_tried, 1, 1000, "grasp candidates tried for IK and planning")
          .number("max_duration", &O::max_duration, 1.0, 600.0, "longest episode (simulated s)")
          .number("impact_force", &O::impact_force, 1.0, 10000.0,
                  "a finger pushing the object harder than this (N) counts as a collision")
          // Physical plausibility: an attempt beyond any of these is rejected as a physics fault.
          .number("max_object_speed", [](O& o) -> double& { return o.plausibility.max_speed; }, 0.1, 1000.0,
                  "fastest plausible object (m/s)")
          .number("max_object_angular_speed", [](O& o) -> double& { return o.plausibility.max_angular_speed; }, 1.0,
                  10000.0, "fastest plausible object spin (rad/s)")
          .number("max_object_acceleration", [](O& o) -> double& { return o.plausibility.max_acceleration; }, 1.0, 1e6,
                  "largest plausible object acceleration between control steps (m/s^2)")
          .number("max_energy_gain", [](O& o) -> double& { return o.plausibility.max_energy_gain; }, 0.001, 1000.0,
                  "energy an object may gain with no robot link touching it (J/kg; 0.5 = a 5 cm rise)")
          .number("max_penetration", [](O& o) -> double& { return o.plausibility.max_penetration; }, 0.001, 1.0,
                  "deepest plausible penetration of the object into the scene (m)");
  return table;
}

ParamList episode_params() { return episode_table().params(); }
EpisodeOptions episode_options(const Params& section) { return episode_table().read(section); }

void check_frame_rate(const EpisodeOptions& episode, double control_hz) {
  const double ratio = control_hz / episode.frame_hz;
  if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6)
    throw ConfigError("episode.frame_hz (" + number_text(episode.frame_hz) + ") must divide physics.control_hz (" +
                      number_text(control_hz) + "): labelled frames are a whole number of control steps apart");
}

}  // namespace densereward
