// Reads datasets written by Hdf5ShardWriter: the episodes of every data_*.hdf5 shard in a
// directory, their attributes and labels, and their camera frames on demand.
#pragma once

#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/common/errors.h"
#include "densereward/episode.h"
#include "densereward/types.h"

namespace densereward {

struct EpisodeSummary {
  std::string shard;  // file path
  std::string group;  // "demo_N"
  int index = 0;      // N
  std::string instruction, failure_mode, source;
  std::uint64_t seed = 0;
  int frames = 0;
  double frame_dt = 0.05;  // seconds between frames (the "frame_dt" attribute; 20 Hz before it was kept)
  std::vector<float> rewards, progress;
  std::vector<std::int8_t> phases;
  std::vector<Vec3> ee_positions, object_positions;
  std::vector<float> gripper;        // obs/robot0_gripper_qpos, one per frame
  std::vector<std::string> cameras;  // names with an <name>_image dataset
  std::string object, container;     // library kinds of the target and the container
  std::vector<Event> events;         // from the "events" attribute, in order
  // The failure mode's curve anchors ("failure": the frame its failure happened), from the
  // "curve_anchors" attribute; nullopt for a dataset written before it was stored.
  std::optional<std::map<std::string, int>> curve_anchors;
  // What the appearance draw chose (the "appearance" attribute, JSON); empty before it was stored.
  std::string appearance;
  // A branch of an imported demonstration: what it branched and the last frame kept from it (the
  // "branch_of" and "branch_frame" attributes); -1 for an episode of its own.
  std::string branch_of;
  int branch_frame = -1;
  // The CRC of each array as written (the "part_checksums" attribute), so the camera frames are
  // checked when they are read; empty for an episode written before it was stored.
  std::map<std::string, std::uint32_t> part_checksums;
};

// An episode (or a whole shard) that cannot be used as it is: unreadable, a label that is not a
// number in [0, 1], or an array that does not match its checksum.
struct DamagedEpisode {
  std::string where;  // "demo_3 in 'DIR/data_000.hdf5'", or a shard
  std::string what;
};

// Thrown for a damaged episode (RunError, exit 1), its text naming the episode, the file and what
// is wrong; a reader that skips damaged episodes lists them instead.
class DamagedEpisodeError : public RunError {
 public:
  DamagedEpisodeError(DamagedEpisode d);
  DamagedEpisode damage;
};

// A camera as it drew an episode (cameras/<name>/ of the episode group): K in pixels and the
// camera's pose in the world at every frame (x right, y down, z forward).
struct StoredCamera {
  CameraIntrinsics intrinsics;
  std::vector<Pose> poses;
};

// The shard files of a dataset directory: regular files named *.hdf5, sorted (a directory of that
// name, or pending/ and *.tmp files of a run in progress, are not shards). Empty when none.
std::vector<std::string> shard_files(const std::string& dir);

// One shard as `densereward inspect` lists it: its episodes and frames (the sum of the episodes'
// num_samples), or why it cannot be read (empty when it can).
struct ShardCount {
  std::string file;
  long long episodes = 0, frames = 0;
  std::string unreadable;
};

// Every shard of `dir` counted, in shard_files' order; one that cannot be read is listed with its
// reason rather than thrown.
std::vector<ShardCount> count_shards(const std::string& dir);

// Every episode is checked as it is read: its labels (rewards, progress) finite and in [0, 1], and
// the arrays it reads against their checksums (when the episode stores them: part_checksums).
// A damaged episode, or a shard that cannot be read, is refused with DamagedEpisodeError naming
// it; with `skip_damaged` it is left out of episodes() and listed in damaged() instead.
class DatasetReader {
 public:
  // Throws ConfigError when `dir` holds no shard, DamagedEpisodeError for a damaged one (unless skipping).
  explicit DatasetReader(const std::string& dir, bool skip_damaged = false);
  ~DatasetReader();
  [[nodiscard]] const std::vector<EpisodeSummary>& episodes() const { return episodes_; }
  [[nodiscard]] const std::vector<DamagedEpisode>& damaged() const { return damaged_; }
  [[nodiscard]] bool skips_damaged() const { return skip_damaged_; }
  [[nodiscard]] const std::string& dir() const { return dir_; }
  // All frames of one camera of an episode, in order; DamagedEpisodeError when they cannot be read
  // or do not match their checksum.
  [[nodiscard]] std::vector<Image> images(const EpisodeSummary& episode, const std::string& camera) const;
  // The stored parameters of one camera of an episode; RunError naming the episode and file when the
  // episode has none (written before 2026-12-21) or they are damaged.
  [[nodiscard]] StoredCamera camera(const EpisodeSummary& episode, const std::string& camera) const;

 private:
  std::string dir_;
  bool skip_damaged_ = false;
  std::vector<EpisodeSummary> episodes_;
  std::vector<DamagedEpisode> damaged_;
};

// "skipped N damaged episodes: WHERE: WHAT; ..." for a command's output; empty when none.
std::string damaged_summary(const std::vector<DamagedEpisode>& damaged);

}  // namespace densereward
