// Writes episodes in the robomimic / LIBERO HDF5 layout, one file per shard of episodes:
//
//   data/                          attrs: total (frames), env_args (JSON), densereward_version
//     demo_N/                      attrs: num_samples, instruction, failure_mode, source, seed,
//                                         config_digest, events (JSON), phases (JSON)
//       obs/<camera>_image         (T, H, W, 3) uint8, chunked per frame, gzip
//       obs/robot0_joint_pos       (T, dof)   obs/robot0_joint_vel (T, dof)
//       obs/robot0_eef_pos (T, 3)  obs/robot0_eef_quat (T, 4, xyzw)  obs/robot0_gripper_qpos (T, 1)
//       obs/object_pos (T, 3)      obs/object_quat (T, 4, xyzw)
//       actions (T, dof + 1)       arm joint targets and the gripper opening command
//       rewards (T,) float32       the dense label, 3 decimals
//       dones (T,) uint8           1 on the last frame
//       states (T, S) float64      joint pos, joint vel, opening, object pos + quat
//       phase (T,) int8            0 reach .. 5 return
//       progress (T,) float32      measured progress the label was made from
//       contacts (T, 3) uint8      gripper-object, object-table, robot-scene
//
// Every episode is flushed to disk when written, so a run that stops leaves the episodes already
// written readable.
#pragma once

#include <memory>
#include <string>

#include "core/episode/episode_result.h"

namespace densereward {

class Hdf5ShardWriter {
 public:
  // Creates (truncates) `path`; throws RunError when it cannot.
  Hdf5ShardWriter(const std::string& path, const std::string& env_args_json);
  ~Hdf5ShardWriter();
  Hdf5ShardWriter(const Hdf5ShardWriter&) = delete;
  Hdf5ShardWriter& operator=(const Hdf5ShardWriter&) = delete;

  // Appends demo_<index>; throws RunError naming the file on a write error.
  void write(int index, const EpisodeResult& episode, const std::string& config_digest);
  [[nodiscard]] int episodes() const { return episodes_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  int episodes_ = 0;
  long frames_ = 0;
};

// JSON of an episode's events: [{"type": ..., "frame": ..., "time": ..., "detail": ...}, ...].
std::string events_json(const EventLog& events);

// The shards' env_args attribute: {"config_digest": ..., "source": ...}.
std::string env_args_json(const std::string& config_digest, const std::string& source);

}  // namespace densereward
