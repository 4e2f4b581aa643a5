// The committer: every file a `generate` run writes goes through here, in the order that lets a
// run killed at any instant lose only the episodes in flight (see run_directory.h):
//   1. an accepted episode's pending file, under a temporary name, and its previews
//      (write_episode_files: by the committer's thread, or by the worker process that ran it);
//   2. the pending file renamed into place, then the slot's journal line (commit);
//   3. a shard joined from its pending files once every slot of it is done, the pending files
//      then removed (commit, restore, write_open_shards).
// A Committer is used by one thread, the run's writer.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/dataset/hdf5_writer.h"
#include "core/episode/episode_result.h"
#include "core/pipeline/run_directory.h"
#include "core/pipeline/slot_plan.h"

namespace densereward {

// What the files of every episode of a run carry and where its previews go.
struct EpisodeFiles {
  std::string env_args;      // the shards' env_args attribute
  std::string digest;        // the config digest each episode records
  std::string previews_dir;  // "" for no previews
  double fps = 20;           // of the preview videos
  std::map<std::string, PluginOrigin> modes;  // by mode label: the plugin each episode records
};

// Step 1: the episode in `pending_tmp` (synced to disk) and its previews.
void write_episode_files(const std::string& pending_tmp, int slot, const EpisodeResult& episode, const EpisodeFiles& f);

// A finished slot, as the slot loop hands it over: its record, with its episode when accepted.
struct Finished {
  SlotRecord record;
  EpisodeResult episode;     // thread isolation: written by the committer
  std::string instruction;
  bool prewritten = false;   // process isolation: the worker wrote the pending file's .tmp
};

class Committer {
 public:
  Committer(RunDirectory& dir, const SlotPlan& plan, int episodes_per_shard, EpisodeFiles files);

  // A resumed run: the journal's slots of this shard whose episode is stored (in a pending file or
  // a shard) are done; shards a kill left unwritten once all their slots were done are written.
  void restore(std::vector<SlotRecord> journal);
  // Steps 1-3 for one finished slot; returns one line about it for the progress display.
  std::string commit(Finished& finished);
  // When no slot will ever be added: the shards still open (a stopped mode leaves gaps in them).
  void write_open_shards();

  [[nodiscard]] const std::map<int, SlotRecord>& done() const { return done_; }

 private:
  [[nodiscard]] int shard_of(int slot) const { return position_.at(slot) / per_shard_; }
  [[nodiscard]] bool shard_ready(int f) const;
  void write_shard(int f);

  RunDirectory& dir_;
  const SlotPlan& plan_;
  int per_shard_;
  EpisodeFiles files_;
  std::map<int, int> position_;  // slot -> position in this shard's list
  std::vector<bool> shard_written_;
  std::map<int, SlotRecord> done_;  // slot -> record
};

}  // namespace densereward
