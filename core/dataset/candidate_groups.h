// Candidate groups: the candidates MPC rolled out from one state, each with the frames a scorer saw
// (history by time, densereward/history.h) and the dataset's label of the state it reached, kept
// for a ranking loss (RewardTrainer::add_group). One HDF5 file per recording:
//
//   /                 attrs: format ("densereward-candidate-groups-1"), cameras (JSON list),
//                            history, history_stride_s, size, source (what recorded it)
//   groups/group_N/   attrs: task, instruction, chooser (the row that picked), seed (the MPC
//                            episode's scene seed), episode, step, chosen (candidate index),
//                            frame_index and episode_length (the scorer's ScoreInput; files of
//                            earlier releases lack them, read as 0: unknown)
//     frames          (K, V * (H + 1), S, S, 3) uint8: per candidate, each camera's history
//                     (oldest first) then its current frame; chunked per candidate, gzip
//     labels          (K,) float32   the label of the state each candidate reached
//     distances       (K,) float32   the true end-effector-object distance after it (m)
//     scores          (K,) float32   the chooser's score of it
//     object_regions, container_regions
//                     (K, V, 3) float32  where each candidate's current frame of each camera shows
//                     the target object and the container: x, y, radius (px of the stored frame;
//                     NaN: behind the camera). Files of earlier releases lack them.
//
// Every group is flushed when written, so a recording that stops leaves the groups before it
// readable.
#pragma once

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "densereward/types.h"

namespace densereward {

// How the frames of a group were picked and sized.
struct GroupShape {
  std::vector<std::string> cameras;
  int history = 2;
  double history_stride = 0.2;  // seconds
  int size = 96;                // frames are size x size
  [[nodiscard]] int frames_per_candidate() const { return static_cast<int>(cameras.size()) * (history + 1); }
  [[nodiscard]] std::string describe() const;  // "cameras exterior+wrist, history 2, stride 0.2 s, 96 px"
  bool operator==(const GroupShape&) const = default;
};

// Where a frame shows a body: the disc around it (pixels: x right, y down); NaN when the body is
// behind the camera.
struct ImageRegion {
  float x = std::nanf(""), y = std::nanf(""), radius = std::nanf("");
  [[nodiscard]] bool known() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(radius); }
};

struct CandidateGroup {
  std::string task, instruction, chooser;
  std::uint64_t seed = 0;
  int episode = 0, step = 0, chosen = -1;
  int frame_index = 0, episode_length = 0;       // as the scorer's ScoreInput had them
  std::vector<float> labels, distances, scores;  // one per candidate
  std::vector<std::vector<Image>> frames;        // [candidate][shape.frames_per_candidate()]
  // [candidate][camera]: where its current frames show the target and the container; empty when
  // not recorded (files of earlier releases).
  std::vector<std::vector<ImageRegion>> object_regions, container_regions;
};

class CandidateGroupWriter {
 public:
  // Creates (truncates) `path`; throws RunError naming it when it cannot.
  CandidateGroupWriter(const std::string& path, const GroupShape& shape, const std::string& source);
  ~CandidateGroupWriter();
  CandidateGroupWriter(const CandidateGroupWriter&) = delete;
  CandidateGroupWriter& operator=(const CandidateGroupWriter&) = delete;
  // Appends group_<count>; throws RunError naming the file when the group does not fit the shape
  // or cannot be written.
  void write(const CandidateGroup& group);
  [[nodiscard]] int groups() const { return groups_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  GroupShape shape_;
  int groups_ = 0;
};

class CandidateGroupReader {
 public:
  // Reads the file's shape and the groups' attributes and labels; throws ConfigError when it is
  // not a candidate-group file, RunError naming the file and group when it is damaged.
  explicit CandidateGroupReader(const std::string& path);
  ~CandidateGroupReader();
  [[nodiscard]] const GroupShape& shape() const { return shape_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& source() const { return source_; }
  // Every group without its frames (`frames` empty), in file order.
  [[nodiscard]] const std::vector<CandidateGroup>& groups() const { return groups_; }
  // Group k's frames, [candidate][frame].
  [[nodiscard]] std::vector<std::vector<Image>> frames(size_t k) const;

 private:
  std::string path_, source_;
  GroupShape shape_;
  std::vector<CandidateGroup> groups_;
  std::vector<std::string> names_;  // HDF5 group names, parallel to groups_
};

}  // namespace densereward
