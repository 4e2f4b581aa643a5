// The output directory of a `generate` run, made so that a run killed at any instant loses only
// the episodes in flight:
//
//   .lock               flock()ed while a run writes here; a second run is refused
//   run.json            the settings a resume must match, and the run's status
//   journal.jsonl       one line per finished episode slot (accepted or given up), fsync'd
//   pending/demo_N.hdf5 an accepted episode in a file of its own, renamed into place whole
//   data_NNN.hdf5       shards joined from pending files once all their slots are done
//   previews/, config.yaml, stats.json, stats.md
//
// A slot is done when its journal line exists and its episode is in a pending file or a shard.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/episode/episode_result.h"

namespace densereward {

// What a resume must match, and what `merge` checks across shards.
struct RunSettings {
  std::string config_digest;
  std::string source;
  int episodes = 0, episodes_per_mode = 0;
  std::uint64_t seed = 1;
  int episodes_per_shard = 50;
  bool previews = true;
  int max_attempts = 20;
  int shard_index = 0, shard_count = 1;
  std::string modes;  // --modes, comma-separated ("" = all)
  int slots = 0;  // episode slots of the whole (unsharded) run
  std::string status = "running";  // running | complete | incomplete | interrupted
};

// One finished episode slot.
struct SlotRecord {
  int slot = 0;
  std::string mode;
  bool accepted = false;
  std::uint64_t seed = 0;  // of the accepted attempt (or the last one tried)
  int attempts = 0;
  long frames = 0;
  std::map<std::string, int> rejections;
  std::map<std::string, std::string> rejection_details;  // the latest detail (its numbers) per reason
  StageTimes times;
  std::string stopped;  // set when this slot stopped its mode for another reason than its attempts
                        // (a plugin that kept crashing its worker process)
};

class RunDirectory {
 public:
  // Creates `dir` and takes its lock; throws ConfigError when another process holds it.
  explicit RunDirectory(std::string dir);
  ~RunDirectory();
  RunDirectory(const RunDirectory&) = delete;
  RunDirectory& operator=(const RunDirectory&) = delete;

  [[nodiscard]] const std::string& dir() const { return dir_; }
  // Whether the directory already holds a run or a dataset.
  [[nodiscard]] bool holds_run() const;
  // Removes what a run writes here (shards, pending, previews, journal, run.json, stats).
  void clear();
  // Removes the temporary files of a run that was killed (*.tmp, pending/*.tmp, *.part.mp4, the
  // *.tmp.room file that checks the room for a shard being joined).
  void remove_temporaries();

  [[nodiscard]] RunSettings read_settings() const;  // ConfigError naming run.json when unreadable
  void write_settings(const RunSettings& s) const;
  // The journal's complete lines; a torn last line (a kill mid-write) is cut off the file.
  [[nodiscard]] std::vector<SlotRecord> read_journal() const;
  void append(const SlotRecord& r);

  [[nodiscard]] std::string pending_file(int slot) const;
  [[nodiscard]] std::string shard_file(int index) const;

 private:
  std::string dir_;
  int lock_fd_ = -1;
  int journal_fd_ = -1;
};

// Differences between two effective configs (YAML text) as "key: A -> B" lines.
std::vector<std::string> config_differences(const std::string& before, const std::string& now);
// Differences between two runs' settings, the same way (ignoring status).
std::vector<std::string> settings_differences(const RunSettings& before, const RunSettings& now);

std::string settings_json(const RunSettings& s);
RunSettings settings_from_json(const std::string& text, const std::string& where);
std::string slot_json(const SlotRecord& r);
SlotRecord slot_from_json(const std::string& line);  // throws std::exception on a bad line

}  // namespace densereward
