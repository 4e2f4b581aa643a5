// An accepted episode made up frame by frame, for tests of what reads datasets (evaluation,
// shaping): its labels are given, its joints zero, its one camera ("exterior") 8 x 8 grey frames
// that brighten frame by frame.
#pragma once

#include <string>
#include <vector>

#include "core/episode/episode_result.h"

namespace densereward::testing {

inline EpisodeResult synthetic_episode(const std::string& mode, const std::vector<double>& labels) {
  EpisodeResult r;
  r.accepted = true;
  r.record.failure_mode = mode;
  r.record.source = "mujoco";
  r.record.instruction = "put the lemon in the bowl";
  r.camera_names = {"exterior"};
  r.images.resize(1);
  for (size_t t = 0; t < labels.size(); ++t) {
    FrameRecord f;
    f.reward = labels[t];
    f.progress = labels[t];
    f.joint_positions = VecX::Zero(7);
    f.joint_velocities = VecX::Zero(7);
    f.action = VecX::Zero(8);
    r.record.frames.push_back(f);
    Image im;
    im.width = im.height = 8;
    im.pixels.assign(8 * 8 * 3, static_cast<std::uint8_t>(30 * t));
    r.images[0].push_back(im);
  }
  return r;
}

}  // namespace densereward::testing
