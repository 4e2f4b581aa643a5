#include "core/dataset/dataset_verify.h"

#include <H5Cpp.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "core/common/errors.h"
#include "core/dataset/episode_checksum.h"
#include "core/dataset/hdf5_reader.h"

namespace fs = std::filesystem;

namespace densereward {

VerifyReport verify_dataset(const std::string& dir) {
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
    const std::string file = p.filename().string();
    try {
      H5::H5File f(p.string(), H5F_ACC_RDONLY);
      H5::Group data = f.openGroup("data");
      for (hsize_t i = 0; i < data.getNumObjs(); ++i) {
        const std::string name = data.getObjnameByIdx(i);
        ++r.episodes;
        try {
          present.insert(std::stoi(name.substr(name.find('_') + 1)));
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
          r.corrupt.push_back({file + " " + name, "unreadable: " + e.getDetailMsg()});
        }
      }
    } catch (const H5::Exception& e) {
      r.corrupt.push_back({file, "unreadable shard: " + e.getDetailMsg()});
    }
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
