#include "core/dataset/dataset_verify.h"

#include <H5Cpp.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/tab_lines.h"
#include "core/dataset/episode_checksum.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/hdf5_safe_read.h"

namespace fs = std::filesystem;

namespace densereward {

namespace {

// What checking one shard found.
struct ShardCheck {
  int episodes = 0, ok = 0, unchecked = 0;
  std::set<int> present;
  std::vector<VerifyProblem> corrupt;
};

ShardCheck check_shard(const fs::path& p) {
  ShardCheck r;
  const std::string file = p.filename().string();
  try {
    H5::H5File f(p.string(), H5F_ACC_RDONLY);
    H5::Group data = f.openGroup("data");
    for (hsize_t i = 0; i < data.getNumObjs(); ++i) {
      const std::string name = data.getObjnameByIdx(i);
      ++r.episodes;
      try {
        r.present.insert(std::stoi(name.substr(name.find('_') + 1)));
      } catch (const std::exception&) {
      }
      try {
        H5::Group demo = data.openGroup(name);
        if (!demo.attrExists("checksum")) {
          ++r.unchecked;
          continue;
        }
        std::string expected;
        H5::Attribute a = demo.openAttribute("checksum");
        a.read(a.getStrType(), expected);
        const std::string actual = recompute_checksum(demo);
        if (actual == expected) ++r.ok;
        else r.corrupt.push_back({file + " " + name, "checksum mismatch (stored " + expected + ", data gives " + actual + ")"});
      } catch (const H5::Exception& e) {
        r.corrupt.push_back({file + " " + name, "unreadable: " + hdf5_failure(e)});
      } catch (const RunError& e) {
        r.corrupt.push_back({file + " " + name, std::string("damaged: ") + e.what()});
      }
    }
  } catch (const H5::Exception& e) {
    r.corrupt.push_back({file, "unreadable shard: " + hdf5_failure(e)});
  } catch (const RunError& e) {
    r.corrupt.push_back({file, std::string("damaged shard: ") + e.what()});
  }
  return r;
}

// check_shard() in a child process: HDF5 1.10 itself can crash on a damaged file (its object
// header parser over-reads; tests/fuzz/hdf5_library/), and `verify` is what people run on
// damaged files, so such a shard is reported as corrupt instead of taking verify down.
ShardCheck check_shard_isolated(const fs::path& p) {
  int fds[2];
  if (::pipe(fds) != 0) return check_shard(p);
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return check_shard(p);
  }
  if (pid == 0) {
    ::close(fds[0]);
    const ShardCheck r = check_shard(p);
    std::string out = "counts\t" + std::to_string(r.episodes) + "\t" + std::to_string(r.ok) + "\t" +
                      std::to_string(r.unchecked) + "\n";
    for (int i : r.present) out += "present\t" + std::to_string(i) + "\n";
    for (const VerifyProblem& c : r.corrupt) out += "corrupt\t" + one_field(c.where) + "\t" + one_field(c.what) + "\n";
    ::_exit(write_all(fds[1], out) ? 0 : 3);
  }
  ::close(fds[1]);
  std::string text;
  char buf[65536];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ShardCheck r;
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how =
        WIFSIGNALED(status) ? signal_name(WTERMSIG(status)) : "exit " + std::to_string(WEXITSTATUS(status));
    r.corrupt.push_back({p.filename().string(), "unreadable shard: the HDF5 library crashed reading it (" + how + ")"});
    return r;
  }
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const std::vector<std::string> f = split_tabs(line);
    if (f.size() == 4 && f[0] == "counts") {
      r.episodes = std::stoi(f[1]);
      r.ok = std::stoi(f[2]);
      r.unchecked = std::stoi(f[3]);
    } else if (f.size() == 2 && f[0] == "present") {
      r.present.insert(std::stoi(f[1]));
    } else if (f.size() == 3 && f[0] == "corrupt") {
      r.corrupt.push_back({f[1], f[2]});
    }
  }
  return r;
}

}  // namespace

VerifyReport verify_dataset(const std::string& dir, bool isolate_shards) {
  std::vector<fs::path> shards;
  for (const std::string& f : shard_files(dir)) shards.push_back(f);
  const fs::path journal = fs::path(dir) / "journal.jsonl";
  if (shards.empty() && !fs::exists(journal))
    throw ConfigError("'" + dir + "' is not a DenseReward dataset (no data_*.hdf5 shards, no journal.jsonl)");
  VerifyReport r;
  std::set<int> present;
  H5::Exception::dontPrint();
  for (const fs::path& p : shards) {
    ++r.shards;
    const ShardCheck c = isolate_shards ? check_shard_isolated(p) : check_shard(p);
    r.episodes += c.episodes;
    r.ok += c.ok;
    r.unchecked += c.unchecked;
    present.insert(c.present.begin(), c.present.end());
    r.corrupt.insert(r.corrupt.end(), c.corrupt.begin(), c.corrupt.end());
  }
  // Episodes the journal says were accepted but no shard holds (pending ones are not yet joined).
  std::ifstream in(journal);
  std::string line;
  while (std::getline(in, line)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      if (!j.at("accepted").get<bool>()) continue;
      const int slot = j.at("slot").get<int>();
      if (present.count(slot)) continue;
      const bool pending = fs::exists(fs::path(dir) / "pending" / ("demo_" + std::to_string(slot) + ".hdf5"));
      r.missing.push_back({"demo_" + std::to_string(slot),
                           pending ? "in pending/, not yet in a shard (resume the run to join it)"
                                   : "accepted in journal.jsonl but in no shard"});
    } catch (const std::exception&) {
      // A torn last line of a killed run: the resume cuts it.
    }
  }
  return r;
}

}  // namespace densereward
