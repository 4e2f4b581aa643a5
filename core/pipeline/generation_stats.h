// What a `generate` run reports: per mode and overall, accepted episodes, attempts, frames,
// rejections by reason, the time of every stage and the memory the run used. Written as
// stats.json (read by `compare` and the report) and stats.md, by `generate` and by `merge`.
#pragma once

#include <map>
#include <string>

#include "core/episode/episode_result.h"
#include "core/pipeline/run_directory.h"

namespace densereward {

struct ModeStats {
  int target = 0, accepted = 0, attempts = 0;
  std::string stopped;  // why the mode was stopped before its target, empty otherwise
  long frames = 0;
  std::map<std::string, int> rejections;
  double seconds = 0;          // every stage of its attempts (summed over workers)
  double physics_seconds = 0;  // the physics stage of its attempts
};

struct GenerationStats {
  std::string source;
  bool interrupted = false;  // ended by `stop` before every slot was done
  int resumed_slots = 0;     // slots found done in the directory when the run started
  int accepted = 0, attempts = 0;
  long frames = 0;
  double wall_seconds = 0;
  double writing_seconds = 0;  // HDF5 and previews, on the writer thread
  std::map<std::string, ModeStats> modes;  // by mode name
  std::map<std::string, int> rejections;   // by reason, all modes
  std::map<std::string, std::string> rejection_details;  // by reason: the latest detail (its numbers)
  StageTimes times;                        // summed over attempts
  // Resident memory of the process (MB): after the first committed episode, after the last, and
  // its peak; a steady last/first ratio over a long run means nothing accumulates per episode.
  double rss_first_mb = 0, rss_last_mb = 0, rss_peak_mb = 0;
  double worker_peak_mb = 0;  // the largest worker process's peak (process isolation)
  std::string isolation;      // "thread" or "process"
  int worker_restarts = 0;    // worker processes started again after a fault
};

// Adds b's stage times to a's.
void add_times(StageTimes& a, const StageTimes& b);

// Adds a finished slot to the statistics; a slot given up marks its mode stopped.
void add_slot(GenerationStats& stats, const SlotRecord& record);

// stats.json and stats.md text.
std::string stats_json(const GenerationStats& s);
std::string stats_markdown(const GenerationStats& s);

}  // namespace densereward
