#include "core/dataset/episode_split.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/common/seed_hash.h"

namespace fs = std::filesystem;

namespace densereward {

bool in_test_split(std::uint64_t seed, double test_fraction, int index) {
  const auto threshold = static_cast<std::uint64_t>(test_fraction * 1e6);
  return splitmix64(seed * 1000003ULL + static_cast<std::uint64_t>(index)) % 1000000 < threshold;
}

int split_index(int index, const std::string& branch_of) {
  if (branch_of.rfind("demo_", 0) != 0) return index;
  const std::string digits = branch_of.substr(5);
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) return index;
  return std::stoi(digits);
}

SplitOptions dataset_split(const std::string& dir, SplitOptions defaults) {
  const fs::path path = fs::path(dir) / "split.json";
  if (!fs::exists(path)) return defaults;
  std::ifstream in(path);
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    defaults.seed = j.at("seed").get<std::uint64_t>();
    // Files written before the fraction was read back hold it too; 0.2 was the only default.
    defaults.test_fraction = j.value("test_fraction", 0.2);
    if (!(defaults.test_fraction >= 0.0 && defaults.test_fraction <= 1.0)) throw std::invalid_argument("test_fraction");
    (void)j.at("test").size();
  } catch (const std::exception& e) {
    throw ConfigError(path.string() + ": not a split file (" + e.what() + "); delete it to draw the split again");
  }
  return defaults;
}

std::vector<int> split_indices(const DatasetReader& data, const SplitOptions& o) {
  if (o.side != "all" && o.side != "train" && o.side != "test")
    throw ConfigError("--split must be all, train or test, not '" + o.side + "'");
  std::vector<int> all;
  std::map<int, int> key;  // episode index -> the index its side is drawn for (split_index)
  for (const auto& e : data.episodes()) {
    all.push_back(e.index);
    key[e.index] = split_index(e.index, e.branch_of);
  }
  if (o.side == "all") return all;
  const fs::path path = fs::path(data.dir()) / "split.json";
  const SplitOptions split = dataset_split(data.dir(), o);
  if (!fs::exists(path)) {
    // A record of the split: its seed and fraction, and the test episodes of the dataset as it
    // is now (episodes added later, by a resumed run, fall by the same rule).
    std::set<int> test;
    for (int i : all)
      if (in_test_split(split.seed, split.test_fraction, key[i])) test.insert(i);
    Json j;
    j["seed"] = split.seed;
    j["test_fraction"] = split.test_fraction;
    j["test"] = test;
    write_file_atomic(path.string(), json_text(j) + "\n");
  }
  std::vector<int> out;
  for (int i : all)
    if ((o.side == "test") == in_test_split(split.seed, split.test_fraction, key[i])) out.push_back(i);
  return out;
}

}  // namespace densereward
