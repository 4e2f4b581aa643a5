// The `episode:` section: how an episode is executed and labelled. The struct's initialisers are
// the section's defaults; its table (core/common/option_table.h) declares the keys from them, so
// each key, default and doc is written once.
#pragma once

#include "core/episode/plausibility.h"
#include "core/common/option_table.h"
#include "densereward/params.h"

namespace densereward {

struct EpisodeOptions {
  double frame_hz = 20.0;             // labelled frames per second
  double d_place = 0.06;              // Place starts when the TCP is this close (horizontally) to the container
  double pregrasp_distance = 0.10;    // approach stand-off along the grasp axis (m)
  double lift_height = 0.12;          // lift of the TCP after the grasp (m)
  double transport_clearance = 0.10;  // object bottom above the container's rim while moving (m)
  double grip_force = 10.0;           // N per finger
  double close_time = 0.6;            // s
  double settle_time = 0.3;           // s before the episode starts, objects at rest
  bool return_home = false;
  int grasp_views = 3;
  int grasp_view_size = 128;
  double collision_padding = 0.005;   // inflation of scene geometry for planning (m)
  int max_candidates_tried = 10;
  double max_duration = 30.0;         // s of simulated time before the episode is cut
  double impact_force = 40.0;         // N: a finger pushing the object harder than this collides
  PlausibilityLimits plausibility;    // max_object_speed, ... (core/episode/plausibility.h)
};

// The section's table: its keys (types, defaults from EpisodeOptions{}, ranges, docs), reader and JSON.
const OptionTable<EpisodeOptions>& episode_table();
ParamList episode_params();
// Reads a checked `episode:` section.
EpisodeOptions episode_options(const Params& section);
// Labelled frames are a whole number of control steps apart, so episode.frame_hz must divide the
// control rate (physics.control_hz): a ConfigError naming both keys otherwise (a frame rate above
// the control rate would otherwise be written at the control rate, while the files say frame_hz).
void check_frame_rate(const EpisodeOptions& episode, double control_hz);

}  // namespace densereward
