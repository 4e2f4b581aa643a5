// Writes episodes in the robomimic / LIBERO HDF5 layout, one file per shard of episodes:
//
//   data/                          attrs: total (frames), env_args (JSON: robomimic's env_name, type,
//                                  env_kwargs with the action convention), densereward_version,
//                                  image_convention ("opencv": row 0 is the top of the image)
//     demo_N/                      attrs: num_samples, instruction, failure_mode (the mode block's
//                                         label), source, seed, config_digest, events (JSON),
//                                         mode_plugin, mode_library, mode_library_sha256, ...
//       obs/<camera>_image         (T, H, W, 3) uint8, chunked per frame, gzip
//       obs/robot0_joint_pos       (T, dof)   obs/robot0_joint_vel (T, dof)
//       obs/robot0_eef_pos (T, 3)  obs/robot0_eef_quat (T, 4, xyzw)  obs/robot0_gripper_qpos (T, 1)
//       obs/object_pos (T, 3)      obs/object_quat (T, 4, xyzw)
//       obs/object (T, 10)         object pos, quat (xyzw), eef pos - object pos (robosuite's "object")
//       next_obs/<key>             obs/<key> one frame on (virtual datasets: no second copy)
//       actions (T, 7)             end-effector deltas in robomimic's convention (core/dataset/ee_actions.h)
//       actions_joint (T, dof + 1) arm joint targets and the gripper opening command in metres
//   mask/train, mask/valid, mask/<mode>   demo names (written by assemble_shard, hdf5_shards.h)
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

// The plugin that made an episode: its name, its library's path and the SHA-256 of that file.
struct PluginOrigin {
  std::string plugin, library, sha256;
};

// The file is built in memory (libhdf5's core driver) and written to `path` by close() with plain
// POSIX writes: a full disk is then an ordinary write error naming the file, where libhdf5 1.10,
// writing itself, crashes closing a file whose writes failed.
class Hdf5ShardWriter {
 public:
  // Starts the file of `path`; throws RunError when it cannot.
  Hdf5ShardWriter(const std::string& path, const std::string& env_args_json);
  // Closes without reporting (use close() to know that the file was written).
  ~Hdf5ShardWriter();
  // Writes the file to `path` (truncating it) and syncs it; RunError naming the file when it
  // cannot (a full disk), with nothing of it left behind.
  void close();
  Hdf5ShardWriter(const Hdf5ShardWriter&) = delete;
  Hdf5ShardWriter& operator=(const Hdf5ShardWriter&) = delete;

  // Appends demo_<index>, with the attributes mode_plugin, mode_library and mode_library_sha256
  // when `mode` is given; throws RunError naming the file on a write error.
  void write(int index, const EpisodeResult& episode, const std::string& config_digest,
             const PluginOrigin* mode = nullptr);
  [[nodiscard]] int episodes() const { return episodes_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  int episodes_ = 0;
  long frames_ = 0;
  bool closed_ = false;
};

// JSON of an episode's events: [{"type": ..., "frame": ..., "time": ..., "detail": ...}, ...].
std::string events_json(const EventLog& events);

// The shards' env_args attribute: robomimic's environment metadata ({"env_name", "type",
// "env_kwargs"}) and the product's {"config_digest", "source"}.
std::string env_args_json(const std::string& config_digest, const std::string& source, double frame_hz);

// Which way up the stored camera frames are, in robosuite's terms: "opencv", row 0 is the top
// (robosuite's "opengl" and LIBERO's files store them upside down).
inline constexpr const char* kImageConvention = "opencv";

}  // namespace densereward
