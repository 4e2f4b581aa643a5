#include "core/dataset/hdf5_shards.h"

#include <H5Cpp.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_writer.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// Checks that the disk has room for the copies before H5Ocopy writes any of them: HDF5 1.10
// crashes (in H5T_close_real) when a write fails inside H5Ocopy, so a full disk must be found
// here, as an error naming the file. The copies take about what their sources take (chunks are
// copied as they are, compressed). The room is taken by a file of that size beside the shard and
// given back at once (reserving it in the shard itself would leave the shard that much larger:
// HDF5 does not truncate on close).
void check_room(const std::string& tmp, const std::string& path, const std::vector<EpisodeSource>& episodes) {
  std::map<std::string, bool> seen;
  std::uintmax_t need = 1u << 20;
  for (const EpisodeSource& e : episodes)
    if (!seen[e.file]) {
      seen[e.file] = true;
      std::error_code ec;
      const std::uintmax_t size = fs::file_size(e.file, ec);
      if (!ec) need += size + size / 16;
    }
  reserve_room(tmp, need, "shard '" + path + "'");
}

// mask/<name>: the demo names of a subset, as fixed-length byte strings (robomimic decodes each).
void write_mask(H5::Group& mask, const std::string& name, const std::vector<std::string>& demos) {
  size_t width = 1;
  for (const std::string& d : demos) width = std::max(width, d.size());
  std::vector<char> text(demos.size() * width, '\0');
  for (size_t i = 0; i < demos.size(); ++i) std::copy(demos[i].begin(), demos[i].end(), text.begin() + static_cast<long>(i * width));
  H5::StrType type(H5::PredType::C_S1, width);
  type.setStrpad(H5T_STR_NULLPAD);
  const hsize_t n = demos.size();
  H5::DataSet d = mask.createDataSet(name, type, H5::DataSpace(1, &n));
  if (n > 0) d.write(text.data(), type);
}

}  // namespace

void assemble_shard(const std::string& path, const std::vector<EpisodeSource>& episodes, const std::string& env_args,
                    const SplitOptions& split) {
  const std::string tmp = path + ".tmp";
  H5::Exception::dontPrint();
  try {
    long long total = 0;
    {
      check_room(tmp, path, episodes);
      H5::H5File out(tmp, H5F_ACC_TRUNC);
      H5::Group data = out.createGroup("data");
      std::map<std::string, H5::H5File> open;  // each source file opened once
      // robomimic's filter keys; train and valid even when empty.
      std::map<std::string, std::vector<std::string>> masks = {{"train", {}}, {"valid", {}}};
      for (const EpisodeSource& e : episodes) {
        auto it = open.find(e.file);
        if (it == open.end()) it = open.emplace(e.file, H5::H5File(e.file, H5F_ACC_RDONLY)).first;
        const std::string name = "data/" + e.group;
        if (H5Ocopy(it->second.getId(), name.c_str(), out.getId(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
          throw RunError("cannot copy " + e.group + " from '" + e.file + "' into '" + path + "'");
        long long samples = 0;
        it->second.openGroup(name).openAttribute("num_samples").read(H5::PredType::NATIVE_INT64, &samples);
        total += samples;
        const int index = std::stoi(e.group.substr(e.group.find('_') + 1));
        const H5::Group group = it->second.openGroup(name);
        const std::string parent = group.attrExists("branch_of") ? hdf5::read_string_attr(group, "branch_of") : "";
        masks[in_test_split(split.seed, split.test_fraction, split_index(index, parent)) ? "valid" : "train"].push_back(e.group);
        const std::string mode = hdf5::read_string_attr(group, "failure_mode");
        if (!mode.empty() && mode.find('/') == std::string::npos && mode != "." && mode != "train" && mode != "valid")
          masks[mode].push_back(e.group);
      }
      hdf5::write_string_attr(data, "env_args", env_args);
      hdf5::write_string_attr(data, "densereward_version", DENSEREWARD_VERSION);
      hdf5::write_string_attr(data, "image_convention", kImageConvention);
      H5::Group mask = out.createGroup("mask");
      for (const auto& [key, demos] : masks) write_mask(mask, key, demos);
      data.createAttribute("total", H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT64, &total);
      out.flush(H5F_SCOPE_GLOBAL);
    }
    sync_file(tmp);
  } catch (const H5::Exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw RunError("cannot write shard '" + path + "': " + e.getDetailMsg() + " (is the disk full?)");
  } catch (const RunError&) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    const std::string why = ec.message();
    fs::remove(tmp, ec);
    throw RunError("cannot create dataset file '" + path + "': " + why);
  }
}

}  // namespace densereward
