#include "core/pipeline/committer.h"

#include <algorithm>
#include <filesystem>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/hdf5_shards.h"
#include "core/dataset/hdf5_writer.h"
#include "core/dataset/previews.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// Previews are written under temporary names and renamed, like every other output.
void write_previews(const fs::path& dir, int slot, const EpisodeResult& ep, double fps) {
  const fs::path base = dir / ("demo_" + std::to_string(slot));
  write_reward_plot(base.string() + ".part.png", ep);
  write_preview_video(base.string() + ".part.mp4", ep, fps);
  std::error_code ec;
  fs::rename(base.string() + ".part.png", base.string() + "_reward.png", ec);
  if (!ec && fs::exists(base.string() + ".part.mp4")) fs::rename(base.string() + ".part.mp4", base.string() + ".mp4", ec);
  if (ec)
    throw RunError("cannot write the previews of demo_" + std::to_string(slot) + " in '" + dir.string() + "': " +
                   ec.message());
}

}  // namespace

void write_episode_files(const std::string& pending_tmp, int slot, const EpisodeResult& ep, const EpisodeFiles& f) {
  if (!f.previews_dir.empty()) write_previews(f.previews_dir, slot, ep, f.fps);
  Hdf5ShardWriter w(pending_tmp, f.env_args);
  const auto origin = f.modes.find(ep.record.failure_mode);
  w.write(slot, ep, f.digest, origin == f.modes.end() ? nullptr : &origin->second);
  w.close();  // written and synced, or a RunError naming the file
}

Committer::Committer(RunDirectory& dir, const SlotPlan& plan, int episodes_per_shard, EpisodeFiles files)
    : dir_(dir), plan_(plan), per_shard_(episodes_per_shard), files_(std::move(files)) {
  for (size_t k = 0; k < plan_.slots.size(); ++k) position_[plan_.slots[k]] = static_cast<int>(k);
  const size_t n = (plan_.slots.size() + static_cast<size_t>(per_shard_) - 1) / static_cast<size_t>(per_shard_);
  shard_written_.assign(n, false);
  for (size_t f = 0; f < n; ++f) shard_written_[f] = fs::is_regular_file(dir_.shard_file(static_cast<int>(f)));
}

void Committer::restore(std::vector<SlotRecord> journal) {
  for (SlotRecord& r : journal) {
    if (!position_.count(r.slot)) continue;
    const bool stored = !r.accepted || fs::exists(dir_.pending_file(r.slot)) ||
                        shard_written_[static_cast<size_t>(shard_of(r.slot))];
    if (stored) done_[r.slot] = std::move(r);
  }
  for (size_t f = 0; f < shard_written_.size(); ++f)  // a kill between a shard's last slot and its writing
    if (!shard_written_[f] && shard_ready(static_cast<int>(f))) write_shard(static_cast<int>(f));
}

std::string Committer::commit(Finished& fin) {
  const SlotRecord& r = fin.record;
  std::string line;
  if (r.accepted) {
    const std::string file = dir_.pending_file(r.slot);
    if (!fin.prewritten) write_episode_files(file + ".tmp", r.slot, fin.episode, files_);
    std::error_code ec;
    fs::rename(file + ".tmp", file, ec);
    if (ec) throw RunError("cannot write '" + file + "': " + ec.message());
    line = "slot " + std::to_string(r.slot) + " seed " + std::to_string(r.seed) + " " + r.mode + ": accepted, " +
           std::to_string(r.frames) + " frames, \"" + fin.instruction + "\"";
  } else {
    line = "slot " + std::to_string(r.slot) + " " + r.mode + ": given up after " + std::to_string(r.attempts) +
           " attempts" + (r.stopped.empty() ? "" : "; mode " + r.stopped);
  }
  dir_.append(r);
  done_[r.slot] = r;
  const int f = shard_of(r.slot);
  if (!shard_written_[static_cast<size_t>(f)] && shard_ready(f)) write_shard(f);
  return line;
}

void Committer::write_open_shards() {
  for (size_t f = 0; f < shard_written_.size(); ++f)
    if (!shard_written_[f]) write_shard(static_cast<int>(f));
}

bool Committer::shard_ready(int f) const {
  const int wanted = static_cast<int>(plan_.slots.size());
  for (int k = f * per_shard_; k < std::min<int>((f + 1) * per_shard_, wanted); ++k)
    if (!done_.count(plan_.slots[static_cast<size_t>(k)])) return false;
  return true;
}

void Committer::write_shard(int f) {
  const int wanted = static_cast<int>(plan_.slots.size());
  std::vector<EpisodeSource> sources;
  for (int k = f * per_shard_; k < std::min<int>((f + 1) * per_shard_, wanted); ++k) {
    const int s = plan_.slots[static_cast<size_t>(k)];
    const auto it = done_.find(s);
    if (it != done_.end() && it->second.accepted) sources.push_back({dir_.pending_file(s), "demo_" + std::to_string(s)});
  }
  // The split of the run's directory (split.json's, when an earlier eval drew one), else the
  // default `train` and `eval` use.
  assemble_shard(dir_.shard_file(f), sources, files_.env_args, dataset_split(dir_.dir()));
  shard_written_[static_cast<size_t>(f)] = true;
  std::error_code ec;
  for (const EpisodeSource& e : sources) fs::remove(e.file, ec);
}

}  // namespace densereward
