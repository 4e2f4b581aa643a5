#include "core/pipeline/attempt_source.h"

#include "core/common/errors.h"
#include "core/common/tab_lines.h"

namespace densereward {

SlotRecord attempt_record(int slot, const std::string& mode, std::uint64_t seed, const EpisodeResult& ep) {
  SlotRecord r;
  r.slot = slot;
  r.mode = mode;
  r.accepted = ep.accepted;
  r.seed = seed;
  r.attempts = 1;
  r.times = ep.times;
  if (ep.accepted) r.frames = static_cast<long>(ep.record.frames.size());
  else r.rejections[ep.reject_reason] = 1;
  if (!ep.accepted && !ep.reject_detail.empty()) r.rejection_details[ep.reject_reason] = ep.reject_detail;
  return r;
}

EpisodeResult run_attempt(PluginSet& set, const EpisodeRunner& runner, int mode_index, std::uint64_t seed,
                          const std::string& source) {
  EpisodePlugins plugins = set.episode_plugins(mode_index);
  EpisodeResult ep = runner.run(seed, set.modes[static_cast<size_t>(mode_index)].name, plugins);
  ep.record.source = source;
  return ep;
}

Attempt ThreadAttempts::run(int slot, int mode_index, std::uint64_t seed) {
  Attempt a;
  a.episode = run_attempt(set_, runner_, mode_index, seed, source_);
  a.record = attempt_record(slot, set_.modes[static_cast<size_t>(mode_index)].name, seed, a.episode);
  a.instruction = a.episode.record.instruction;
  return a;
}

Attempt ProcessAttempts::run(int slot, int mode_index, std::uint64_t seed) {
  if (!process_) start();
  Attempt a;
  process_->send("attempt\t" + std::to_string(slot) + "\t" + std::to_string(mode_index) + "\t" + std::to_string(seed) +
                 "\t" + pending_tmp_(slot) + "\t" + (previews_dir_.empty() ? "-" : previews_dir_));
  WorkerFault fault;
  const std::optional<std::string> line = process_->receive(fault);
  if (!line) {
    process_.reset();
    a.fault = fault;
    a.record.seed = seed;
    return a;
  }
  const std::vector<std::string> f = split_tabs(*line);
  if (f.size() >= 2 && f[0] == "error") throw RunError(f[1]);
  if (f.size() < 2 || f[0] != "result") throw RunError("worker process: unexpected answer '" + one_field(*line) + "'");
  a.record = slot_from_json(f[1]);
  a.instruction = f.size() > 2 ? f[2] : "";
  a.prewritten = a.record.accepted;
  return a;
}

void ProcessAttempts::start() {
  if (started_) restarts_.fetch_add(1);
  started_ = true;
  process_ = std::make_unique<WorkerProcess>(argv_, limits_);
  WorkerFault fault;
  const std::optional<std::string> line = process_->receive(fault);
  std::string command;
  for (const std::string& a : argv_) command += (command.empty() ? "" : " ") + a;
  if (!line) throw RunError("a worker process died while starting (" + fault.text(limits_) + "); command: " + command);
  const std::vector<std::string> f = split_tabs(*line);
  if (f.size() >= 2 && f[0] == "error") throw RunError(f[1]);
  if (f.size() < 2 || f[0] != "ready")
    throw RunError("a worker process answered '" + one_field(*line) + "' when starting; command: " + command);
  if (f[1] != digest_)
    throw RunError("a worker process loaded a different configuration (digest " + f[1] + ", expected " + digest_ +
                   "); command: " + command);
}

}  // namespace densereward
