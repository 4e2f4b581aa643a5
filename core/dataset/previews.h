// Pictures of an episode for people: a PNG of reward and progress over time with labelled phase
// bands and event markers, and an MP4 of the cameras side by side with that plot running below.
#pragma once

#include <string>

#include "core/episode/episode_result.h"

namespace densereward {

// Both throw RunError naming the file when it cannot be written.
void write_reward_plot(const std::string& path, const EpisodeResult& episode);
void write_preview_video(const std::string& path, const EpisodeResult& episode, double fps);

}  // namespace densereward
