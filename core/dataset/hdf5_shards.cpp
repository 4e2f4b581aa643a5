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
  const std::string room = tmp + ".room";
  const int fd = ::open(room.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw RunError("cannot write shard '" + path + "': " + std::strerror(errno));
  const int r = ::fallocate(fd, 0, 0, static_cast<off_t>(need));
  const int e = errno;
  ::close(fd);
  ::unlink(room.c_str());
  if (r != 0 && e != EOPNOTSUPP && e != ENOSYS)
    throw RunError("cannot write shard '" + path + "': no room for its " + std::to_string(need >> 20) + " MB (" +
                   std::strerror(e) + "; is the disk full?)");
}

}  // namespace

void assemble_shard(const std::string& path, const std::vector<EpisodeSource>& episodes, const std::string& env_args) {
  const std::string tmp = path + ".tmp";
  H5::Exception::dontPrint();
  try {
    long long total = 0;
    {
      check_room(tmp, path, episodes);
      H5::H5File out(tmp, H5F_ACC_TRUNC);
      H5::Group data = out.createGroup("data");
      std::map<std::string, H5::H5File> open;  // each source file opened once
      for (const EpisodeSource& e : episodes) {
        auto it = open.find(e.file);
        if (it == open.end()) it = open.emplace(e.file, H5::H5File(e.file, H5F_ACC_RDONLY)).first;
        const std::string name = "data/" + e.group;
        if (H5Ocopy(it->second.getId(), name.c_str(), out.getId(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT) < 0)
          throw RunError("cannot copy " + e.group + " from '" + e.file + "' into '" + path + "'");
        long long samples = 0;
        it->second.openGroup(name).openAttribute("num_samples").read(H5::PredType::NATIVE_INT64, &samples);
        total += samples;
      }
      H5::StrType type(H5::PredType::C_S1, env_args.empty() ? 1 : env_args.size());
      data.createAttribute("env_args", type, H5::DataSpace(H5S_SCALAR)).write(type, env_args.empty() ? std::string(" ") : env_args);
      const std::string version = "0.1.0";
      H5::StrType vtype(H5::PredType::C_S1, version.size());
      data.createAttribute("densereward_version", vtype, H5::DataSpace(H5S_SCALAR)).write(vtype, version);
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
