#include "core/dataset/episode_split.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/common/seed_hash.h"

namespace fs = std::filesystem;

namespace densereward {

std::vector<int> split_indices(const DatasetReader& data, const SplitOptions& o) {
  if (o.side != "all" && o.side != "train" && o.side != "test")
    throw ConfigError("--split must be all, train or test, not '" + o.side + "'");
  std::vector<int> all;
  for (const auto& e : data.episodes()) all.push_back(e.index);
  if (o.side == "all") return all;
  const fs::path path = fs::path(data.dir()) / "split.json";
  std::set<int> test;
  if (fs::exists(path)) {
    std::ifstream in(path);
    try {
      const nlohmann::json j = nlohmann::json::parse(in);
      for (const auto& i : j.at("test")) test.insert(i.get<int>());
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(path.string() + ": not a split file (" + e.what() + "); delete it to draw the split again");
    }
  } else {
    const auto threshold = static_cast<std::uint64_t>(o.test_fraction * 1e6);
    for (int i : all)
      if (splitmix64(o.seed * 1000003ULL + static_cast<std::uint64_t>(i)) % 1000000 < threshold) test.insert(i);
    Json j;
    j["seed"] = o.seed;
    j["test_fraction"] = o.test_fraction;
    j["test"] = test;
    write_file_atomic(path.string(), json_text(j) + "\n");
  }
  std::vector<int> out;
  for (int i : all)
    if ((o.side == "test") == (test.count(i) > 0)) out.push_back(i);
  return out;
}

}  // namespace densereward
