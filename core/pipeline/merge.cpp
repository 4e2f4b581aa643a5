#include "core/pipeline/merge.h"

#include <H5Cpp.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/hdf5_shards.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

struct Shard {
  std::string dir;
  RunSettings settings;
  std::vector<SlotRecord> journal;
  std::map<int, EpisodeSource> episodes;  // slot -> where its episode is
  std::map<int, std::uint64_t> seeds;     // slot -> seed, as the shard files say
};

bool is_run(const fs::path& d) { return fs::exists(d / "run.json"); }

std::vector<std::string> expand(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    if (!fs::is_directory(in)) throw ConfigError("'" + in + "' is not a directory");
    if (is_run(in)) {
      out.push_back(in);
      continue;
    }
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(in))
      if (e.is_directory() && e.path().filename().string().rfind("shard-", 0) == 0 && is_run(e.path()))
        found.push_back(e.path().string());
    if (found.empty())
      throw ConfigError("'" + in + "' is neither a run (no run.json) nor a directory of shard-K-of-N runs");
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

Shard read_shard(const std::string& dir) {
  Shard s;
  s.dir = dir;
  {
    std::ifstream in(fs::path(dir) / "run.json");
    std::stringstream ss;
    ss << in.rdbuf();
    s.settings = settings_from_json(ss.str(), (fs::path(dir) / "run.json").string());
  }
  if (s.settings.status != "complete")
    throw ConfigError("shard '" + dir + "' is not complete (status: " + s.settings.status +
                      "); finish it with `densereward generate CONFIG --resume` first");
  std::ifstream journal(fs::path(dir) / "journal.jsonl");
  std::string line;
  int number = 0;
  while (std::getline(journal, line)) {
    ++number;
    try {
      s.journal.push_back(slot_from_json(line));
    } catch (const std::exception& e) {
      throw ConfigError("'" + (fs::path(dir) / "journal.jsonl").string() + "' line " + std::to_string(number) +
                        " is not a slot record: " + e.what());
    }
  }
  H5::Exception::dontPrint();
  for (const std::string& file : shard_files(dir)) {
    const fs::path e(file);
    try {
      H5::H5File f(e.string(), H5F_ACC_RDONLY);
      H5::Group data = f.openGroup("data");
      for (hsize_t i = 0; i < data.getNumObjs(); ++i) {
        const std::string name = data.getObjnameByIdx(i);
        const int slot = std::stoi(name.substr(name.find('_') + 1));
        unsigned long long seed = 0;
        data.openGroup(name).openAttribute("seed").read(H5::PredType::NATIVE_UINT64, &seed);
        if (s.episodes.count(slot))
          throw ConfigError("shard '" + dir + "' holds " + name + " twice ('" + s.episodes[slot].file + "' and '" +
                            e.string() + "')");
        s.episodes[slot] = {e.string(), name};
        s.seeds[slot] = seed;
      }
    } catch (const H5::Exception& ex) {
      throw RunError("cannot read '" + e.string() + "': " + ex.getDetailMsg());
    }
  }
  return s;
}

}  // namespace

MergeSummary merge_shards(const std::vector<std::string>& inputs, const std::string& out_dir, bool overwrite) {
  if (inputs.empty()) throw ConfigError("merge needs at least one shard directory");
  std::vector<Shard> shards;
  for (const std::string& d : expand(inputs)) shards.push_back(read_shard(d));

  // One run, every shard once.
  const Shard& first = shards.front();
  const int n = first.settings.shard_count;
  std::map<int, std::string> by_index;
  for (const Shard& s : shards) {
    RunSettings a = first.settings, b = s.settings;
    a.shard_index = b.shard_index = 0;
    std::vector<std::string> diff = settings_differences(a, b);
    if (a.config_digest != b.config_digest) diff.push_back("config digest " + a.config_digest + " -> " + b.config_digest);
    if (!diff.empty()) {
      std::string text;
      for (const auto& d : diff) text += "\n  " + d;
      throw ConfigError("shards '" + first.dir + "' and '" + s.dir + "' come from different runs:" + text);
    }
    const auto [it, fresh] = by_index.emplace(s.settings.shard_index, s.dir);
    if (!fresh)
      throw ConfigError("shard " + std::to_string(s.settings.shard_index) + "/" + std::to_string(n) + " is given twice: '" +
                        it->second + "' and '" + s.dir + "'");
  }
  std::string missing;
  for (int k = 0; k < n; ++k)
    if (!by_index.count(k)) missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(n);
  if (!missing.empty()) throw ConfigError("the merge lacks shard " + missing + " of this run");

  // No seed and no episode index twice across the shards.
  std::map<std::uint64_t, std::string> seed_owner;
  std::map<int, const Shard*> slot_owner;
  for (const Shard& s : shards)
    for (const auto& [slot, seed] : s.seeds) {
      const std::string here = "demo_" + std::to_string(slot) + " of '" + s.dir + "'";
      if (const auto [it, fresh] = seed_owner.emplace(seed, here); !fresh)
        throw ConfigError("seed " + std::to_string(seed) + " appears twice: " + it->second + " and " + here);
      if (const auto [it, fresh] = slot_owner.emplace(slot, &s); !fresh)
        throw ConfigError("episode demo_" + std::to_string(slot) + " appears twice: in '" + it->second->dir + "' and '" +
                          s.dir + "'");
    }

  RunDirectory out(out_dir);
  for (const Shard& s : shards)
    if (fs::equivalent(s.dir, out_dir)) throw ConfigError("--out '" + out_dir + "' is one of the shards");
  if (out.holds_run()) {
    if (!overwrite)
      throw ConfigError("'" + out_dir + "' already holds a run or dataset; choose another --out or pass --overwrite");
    out.clear();
  }
  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "previews", ec);
  if (ec) throw RunError("cannot create '" + out_dir + "': " + ec.message());

  // Shards of the unsharded run's size, in slot order; previews linked.
  const int per_shard = first.settings.episodes_per_shard;
  // The shards' own environment metadata, as the run wrote it (it names the control rate).
  std::string env_args;
  if (!slot_owner.empty()) {
    const auto& [slot, owner] = *slot_owner.begin();
    try {
      H5::H5File f(owner->episodes.at(slot).file, H5F_ACC_RDONLY);
      env_args = hdf5::read_string_attr(f.openGroup("data"), "env_args");
    } catch (const H5::Exception& ex) {
      throw RunError("cannot read the env_args of '" + owner->dir + "': " + ex.getDetailMsg());
    }
  }
  std::vector<EpisodeSource> batch;
  int file = 0, episodes = 0;
  for (const auto& [slot, owner] : slot_owner) {
    if (slot / per_shard != file && !batch.empty()) {
      assemble_shard(out.shard_file(file), batch, env_args, SplitOptions{});
      batch.clear();
    }
    file = slot / per_shard;
    batch.push_back(owner->episodes.at(slot));
    ++episodes;
    for (const char* suffix : {".mp4", "_reward.png"}) {
      const fs::path p = fs::path(owner->dir) / "previews" / ("demo_" + std::to_string(slot) + suffix);
      if (fs::exists(p)) link_or_copy(p.string(), (fs::path(out_dir) / "previews" / p.filename()).string());
    }
  }
  if (!batch.empty()) assemble_shard(out.shard_file(file), batch, env_args, SplitOptions{});

  MergeSummary summary;
  summary.shards = static_cast<int>(shards.size());
  summary.episodes = episodes;
  GenerationStats& stats = summary.stats;
  stats.source = first.settings.source;
  // A slot redone on resume (its episode file had gone) has two journal lines; the last one is
  // what the shard holds.
  std::map<int, SlotRecord> all;
  for (const Shard& s : shards)
    for (const SlotRecord& r : s.journal) all[r.slot] = r;
  for (const auto& [slot, r] : all) {
    ++stats.modes[r.mode].target;
    add_slot(stats, r);
    out.append(r);
  }
  link_or_copy((fs::path(first.dir) / "config.yaml").string(), (fs::path(out_dir) / "config.yaml").string());
  RunSettings merged = first.settings;
  merged.shard_index = 0;
  merged.shard_count = 1;
  merged.status = "complete";
  out.write_settings(merged);
  write_file_atomic((fs::path(out_dir) / "stats.json").string(), stats_json(stats));
  write_file_atomic((fs::path(out_dir) / "stats.md").string(), stats_markdown(stats));
  return summary;
}

}  // namespace densereward
