#include "core/episode/episode_options.h"

namespace densereward {

ParamList episode_params() {
  const EpisodeOptions d;
  return {param_double("frame_hz", d.frame_hz, 1.0, 200.0, "labelled frames per second"),
          param_double("d_place", d.d_place, 0.005, 1.0,
                       "Place starts when the TCP is this close (horizontally) to the container (m)"),
          param_double("pregrasp_distance", d.pregrasp_distance, 0.02, 0.5, "approach stand-off along the grasp axis (m)"),
          param_double("lift_height", d.lift_height, 0.02, 0.5, "lift of the object after the grasp (m)"),
          param_double("transport_clearance", d.transport_clearance, 0.0, 0.5,
                       "object bottom above the container rim while moving (m)"),
          param_double("grip_force", d.grip_force, 0.5, 200.0, "finger force (N)"),
          param_double("close_time", d.close_time, 0.05, 5.0, "time given to the gripper to close (s)"),
          param_double("settle_time", d.settle_time, 0.0, 5.0, "objects settle this long before the episode (s)"),
          param_bool("return_home", d.return_home, "end with a return to the home pose"),
          param_int("grasp_views", d.grasp_views, 2, 8, "RGB-D views fused for grasp sampling"),
          param_int("grasp_view_size", d.grasp_view_size, 32, 1024, "size of those views (px)"),
          param_double("collision_padding", d.collision_padding, 0.0, 0.05, "scene inflation for planning (m)"),
          param_int("max_candidates_tried", d.max_candidates_tried, 1, 1000, "grasp candidates tried for IK and planning"),
          param_double("max_duration", d.max_duration, 1.0, 600.0, "longest episode (simulated s)"),
          param_double("impact_force", d.impact_force, 1.0, 10000.0,
                       "a finger pushing the object harder than this (N) counts as a collision"),
          // Physical plausibility: an attempt beyond any of these is rejected as a physics fault.
          param_double("max_object_speed", d.plausibility.max_speed, 0.1, 1000.0, "fastest plausible object (m/s)"),
          param_double("max_object_angular_speed", d.plausibility.max_angular_speed, 1.0, 10000.0,
                       "fastest plausible object spin (rad/s)"),
          param_double("max_object_acceleration", d.plausibility.max_acceleration, 1.0, 1e6,
                       "largest plausible object acceleration between control steps (m/s^2)"),
          param_double("max_energy_gain", d.plausibility.max_energy_gain, 0.001, 1000.0,
                       "energy an object may gain with no robot link touching it (J/kg; 0.5 = a 5 cm rise)"),
          param_double("max_penetration", d.plausibility.max_penetration, 0.001, 1.0,
                       "deepest plausible penetration of the object into the scene (m)")};
}

EpisodeOptions episode_options(const Params& s) {
  EpisodeOptions o;
  o.frame_hz = s.get_double("frame_hz");
  o.d_place = s.get_double("d_place");
  o.pregrasp_distance = s.get_double("pregrasp_distance");
  o.lift_height = s.get_double("lift_height");
  o.transport_clearance = s.get_double("transport_clearance");
  o.grip_force = s.get_double("grip_force");
  o.close_time = s.get_double("close_time");
  o.settle_time = s.get_double("settle_time");
  o.return_home = s.get_bool("return_home");
  o.grasp_views = static_cast<int>(s.get_int("grasp_views"));
  o.grasp_view_size = static_cast<int>(s.get_int("grasp_view_size"));
  o.collision_padding = s.get_double("collision_padding");
  o.max_candidates_tried = static_cast<int>(s.get_int("max_candidates_tried"));
  o.max_duration = s.get_double("max_duration");
  o.impact_force = s.get_double("impact_force");
  o.plausibility.max_speed = s.get_double("max_object_speed");
  o.plausibility.max_angular_speed = s.get_double("max_object_angular_speed");
  o.plausibility.max_acceleration = s.get_double("max_object_acceleration");
  o.plausibility.max_energy_gain = s.get_double("max_energy_gain");
  o.plausibility.max_penetration = s.get_double("max_penetration");
  return o;
}

}  // namespace densereward
