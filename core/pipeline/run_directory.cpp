#include "core/pipeline/run_directory.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/dataset/hdf5_reader.h"

namespace fs = std::filesystem;
using json = densereward::Json;  // ordered: keys stay in the order they are set

namespace densereward {
namespace {

json times_json(const StageTimes& t) {
  return {{"scene", t.scene},         {"grasp", t.grasp},         {"ik", t.ik},
          {"planning", t.planning},   {"physics", t.physics},     {"rendering", t.rendering},
          {"labelling", t.labelling}, {"plans", t.plans},         {"plan_seconds", t.plan_seconds},
          {"steps", t.steps},         {"renders", t.renders}};
}

StageTimes times_from(const json& j) {
  StageTimes t;
  t.scene = j.value("scene", 0.0);
  t.grasp = j.value("grasp", 0.0);
  t.ik = j.value("ik", 0.0);
  t.planning = j.value("planning", 0.0);
  t.physics = j.value("physics", 0.0);
  t.rendering = j.value("rendering", 0.0);
  t.labelling = j.value("labelling", 0.0);
  t.plans = j.value("plans", 0);
  t.plan_seconds = j.value("plan_seconds", std::vector<double>{});
  t.steps = j.value("steps", 0L);
  t.renders = j.value("renders", 0L);
  return t;
}

void flatten(const YAML::Node& n, const std::string& prefix, std::map<std::string, std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) flatten(kv.second, prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>(), out);
  } else if (n.IsSequence()) {
    for (size_t i = 0; i < n.size(); ++i) flatten(n[i], prefix + "." + std::to_string(i), out);
  } else {
    out[prefix] = n.IsNull() ? "null" : n.Scalar();
  }
}

}  // namespace

RunDirectory::RunDirectory(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw RunError("cannot create output directory '" + dir_ + "': " + ec.message());
  const std::string lock = (fs::path(dir_) / ".lock").string();
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw RunError("cannot create '" + lock + "': " + std::strerror(errno));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {0};
    const ssize_t n = ::pread(lock_fd_, pid, sizeof(pid) - 1, 0);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw ConfigError("another densereward run" + (n > 0 ? " (pid " + std::string(pid, static_cast<size_t>(n)) + ")" : std::string()) +
                      " is writing into '" + dir_ + "'; wait for it, or choose another --out");
  }
  const std::string me = std::to_string(::getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, me.data(), me.size(), 0) < 0) {
    // The pid is only for the message above; the lock itself is held.
  }
}

RunDirectory::~RunDirectory() {
  if (journal_fd_ >= 0) ::close(journal_fd_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

bool RunDirectory::holds_run() const {
  std::error_code ec;
  if (fs::exists(fs::path(dir_) / "run.json", ec) || fs::exists(fs::path(dir_) / "journal.jsonl", ec)) return true;
  return !shard_files(dir_).empty();
}

void RunDirectory::clear() {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    const bool ours = e.path().extension() == ".hdf5" || name == "run.json" || name == "journal.jsonl" ||
                      name == "stats.json" || name == "stats.md" || name == "config.yaml" || name == "split.json" ||
                      name.ends_with(".tmp");
    if (ours) fs::remove(e.path(), ec);
  }
  fs::remove_all(fs::path(dir_) / "pending", ec);
  fs::remove_all(fs::path(dir_) / "previews", ec);
}

void RunDirectory::remove_temporaries() {
  std::error_code ec;
  for (const fs::path& d : {fs::path(dir_), fs::path(dir_) / "pending", fs::path(dir_) / "previews"}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (name.ends_with(".tmp") || name.ends_with(".tmp.room") || name.ends_with(".part.mp4") || name.ends_with(".part.png"))
        fs::remove(e.path(), ec);
    }
  }
}

RunSettings RunDirectory::read_settings() const {
  const fs::path p = fs::path(dir_) / "run.json";
  std::ifstream in(p);
  if (!in) throw ConfigError("'" + p.string() + "' not found: '" + dir_ + "' holds no run to resume");
  std::stringstream ss;
  ss << in.rdbuf();
  return settings_from_json(ss.str(), p.string());
}

void RunDirectory::write_settings(const RunSettings& s) const { write_file_atomic((fs::path(dir_) / "run.json").string(), settings_json(s), true); }

std::vector<SlotRecord> RunDirectory::read_journal() const {
  const fs::path p = fs::path(dir_) / "journal.jsonl";
  std::vector<SlotRecord> out;
  std::ifstream in(p, std::ios::binary);
  if (!in) return out;
  std::string line;
  std::streamoff good = 0;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline: a line torn by a kill
    try {
      out.push_back(slot_from_json(line));
    } catch (const std::exception&) {
      break;  // a torn or corrupt line ends what can be trusted
    }
    good = in.tellg();
  }
  in.close();
  std::error_code ec;
  if (static_cast<std::uintmax_t>(good) != fs::file_size(p, ec) && !ec) fs::resize_file(p, static_cast<std::uintmax_t>(good), ec);
  return out;
}

void RunDirectory::append(const SlotRecord& r) {
  if (journal_fd_ < 0) {
    const std::string p = (fs::path(dir_) / "journal.jsonl").string();
    journal_fd_ = ::open(p.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (journal_fd_ < 0) throw RunError("cannot open '" + p + "': " + std::strerror(errno));
  }
  const std::string line = slot_json(r) + "\n";
  // One write() of a whole line with O_APPEND, then fsync: a kill leaves the line whole or torn
  // at the end, never interleaved; read_journal() drops a torn one.
  if (::write(journal_fd_, line.data(), line.size()) != static_cast<ssize_t>(line.size()) || ::fsync(journal_fd_) != 0)
    throw RunError("cannot append to '" + (fs::path(dir_) / "journal.jsonl").string() + "' (is the disk full?)");
}

std::string RunDirectory::pending_file(int slot) const {
  return (fs::path(dir_) / "pending" / ("demo_" + std::to_string(slot) + ".hdf5")).string();
}

std::string RunDirectory::shard_file(int index) const {
  char name[32];
  std::snprintf(name, sizeof(name), "data_%03d.hdf5", index);
  return (fs::path(dir_) / name).string();
}

std::vector<std::string> config_differences(const std::string& before, const std::string& now) {
  std::map<std::string, std::string> a, b;
  flatten(YAML::Load(before), "", a);
  flatten(YAML::Load(now), "", b);
  std::vector<std::string> out;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) out.push_back(k + ": " + v + " -> (absent)");
    else if (it->second != v) out.push_back(k + ": " + v + " -> " + it->second);
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) out.push_back(k + ": (absent) -> " + v);
  return out;
}

std::vector<std::string> settings_differences(const RunSettings& a, const RunSettings& b) {
  std::vector<std::string> out;
  auto cmp = [&](const char* name, const auto& x, const auto& y) {
    if (x != y) {
      std::ostringstream os;
      os << name << ": " << x << " -> " << y;
      out.push_back(os.str());
    }
  };
  cmp("--episodes", a.episodes, b.episodes);
  cmp("--episodes-per-mode", a.episodes_per_mode, b.episodes_per_mode);
  cmp("--seed", a.seed, b.seed);
  cmp("--episodes-per-shard", a.episodes_per_shard, b.episodes_per_shard);
  cmp("--no-previews", !a.previews, !b.previews);
  cmp("--max-attempts", a.max_attempts, b.max_attempts);
  cmp("--modes", a.modes.empty() ? std::string("(all)") : a.modes, b.modes.empty() ? std::string("(all)") : b.modes);
  cmp("--shard", std::to_string(a.shard_index) + "/" + std::to_string(a.shard_count),
      std::to_string(b.shard_index) + "/" + std::to_string(b.shard_count));
  return out;
}

std::string settings_json(const RunSettings& s) {
  const json j = {{"config_digest", s.config_digest}, {"source", s.source}, {"episodes", s.episodes},
                  {"episodes_per_mode", s.episodes_per_mode}, {"seed", s.seed},
                  {"episodes_per_shard", s.episodes_per_shard}, {"previews", s.previews},
                  {"max_attempts", s.max_attempts}, {"shard", {s.shard_index, s.shard_count}},
                  {"modes", s.modes}, {"slots", s.slots}, {"status", s.status}};
  return json_text(j, 2) + "\n";
}

RunSettings settings_from_json(const std::string& text, const std::string& where) {
  try {
    const json j = json::parse(text);
    RunSettings s;
    s.config_digest = j.at("config_digest").get<std::string>();
    s.source = j.value("source", std::string());
    s.episodes = j.at("episodes").get<int>();
    s.episodes_per_mode = j.at("episodes_per_mode").get<int>();
    s.seed = j.at("seed").get<std::uint64_t>();
    s.episodes_per_shard = j.at("episodes_per_shard").get<int>();
    s.previews = j.at("previews").get<bool>();
    s.max_attempts = j.at("max_attempts").get<int>();
    s.shard_index = j.at("shard").at(0).get<int>();
    s.shard_count = j.at("shard").at(1).get<int>();
    s.slots = j.at("slots").get<int>();
    s.modes = j.value("modes", std::string());
    s.status = j.value("status", std::string("running"));
    return s;
  } catch (const json::exception& e) {
    throw ConfigError("'" + where + "' is not a run description written by `densereward generate`: " + e.what());
  }
}

std::string slot_json(const SlotRecord& r) {
  const json j = {{"slot", r.slot},       {"mode", r.mode},         {"accepted", r.accepted},
                  {"seed", r.seed},       {"attempts", r.attempts}, {"frames", r.frames},
                  {"rejections", r.rejections}, {"times", times_json(r.times)}};
  if (r.stopped.empty() && r.rejection_details.empty()) return json_text(j);
  json with = j;
  if (!r.rejection_details.empty()) with["rejection_details"] = r.rejection_details;
  if (!r.stopped.empty()) with["stopped"] = r.stopped;
  return json_text(with);
}

SlotRecord slot_from_json(const std::string& line) {
  const json j = json::parse(line);
  SlotRecord r;
  r.slot = j.at("slot").get<int>();
  r.mode = j.at("mode").get<std::string>();
  r.accepted = j.at("accepted").get<bool>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.attempts = j.at("attempts").get<int>();
  r.frames = j.at("frames").get<long>();
  r.rejections = j.at("rejections").get<std::map<std::string, int>>();
  r.rejection_details = j.value("rejection_details", std::map<std::string, std::string>());
  r.times = times_from(j.value("times", json::object()));
  r.stopped = j.value("stopped", std::string());
  return r;
}

}  // namespace densereward
