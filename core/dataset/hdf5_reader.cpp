#include "core/dataset/hdf5_reader.h"

#include <cstring>

#include <H5Cpp.h>

#include <algorithm>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "core/common/errors.h"
#include "core/dataset/episode_checksum.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_safe_read.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

using hdf5::read_string_attr;

// `of`: whose dataset it is, for the error ("demo_3 in 'dir/data_000.hdf5'").
template <class T>
std::vector<T> read_all(const H5::Group& g, const std::string& name, const H5::PredType& type, const std::string& of) {
  H5::DataSet d = g.openDataSet(name);
  const std::vector<unsigned char> bytes = read_checked(d, type.getId(), "'" + name + "' of " + of);
  std::vector<T> out(bytes.size() / sizeof(T));
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<unsigned char*>(out.data()));
  return out;
}

// The "events" attribute: a JSON list of {type, frame, time, detail}.
std::vector<Event> parse_events(const std::string& text, const std::string& where) {
  std::vector<Event> out;
  if (text.empty()) return out;
  try {
    for (const auto& j : nlohmann::json::parse(text)) {
      Event e;
      e.type = j.at("type").get<std::string>();
      e.frame = j.at("frame").get<int>();
      e.time = j.value("time", 0.0);
      e.detail = j.value("detail", std::string());
      out.push_back(std::move(e));
    }
  } catch (const nlohmann::json::exception& ex) {
    throw RunError("cannot read the events of " + where + ": " + ex.what());
  }
  return out;
}

// The "curve_anchors" attribute: a JSON object of anchor name -> frame.
std::map<std::string, int> parse_anchors(const std::string& text, const std::string& where) {
  try {
    return nlohmann::json::parse(text).get<std::map<std::string, int>>();
  } catch (const nlohmann::json::exception& ex) {
    throw RunError("cannot read the curve anchors of " + where + ": " + ex.what());
  }
}

}  // namespace

std::vector<std::string> shard_files(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".hdf5" && e.is_regular_file(ec)) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<ShardCount> count_shards(const std::string& dir) {
  H5::Exception::dontPrint();
  std::vector<ShardCount> out;
  for (const std::string& file : shard_files(dir)) {
    ShardCount c;
    c.file = file;
    try {
      H5::H5File f(file, H5F_ACC_RDONLY);
      H5::Group data = f.openGroup("data");
      const hsize_t n = data.getNumObjs();
      for (hsize_t i = 0; i < n; ++i) {
        H5::Group demo = data.openGroup(data.getObjnameByIdx(i));
        long long samples = 0;
        demo.openAttribute("num_samples").read(H5::PredType::NATIVE_INT64, &samples);
        c.frames += samples;
      }
      c.episodes = static_cast<long long>(n);
    } catch (const H5::Exception& e) {
      c.unreadable = hdf5_failure(e);
      c.episodes = c.frames = 0;
    }
    out.push_back(c);
  }
  return out;
}

DamagedEpisodeError::DamagedEpisodeError(DamagedEpisode d)
    : RunError("damaged episode " + d.where + ": " + d.what +
               " (`densereward verify` checks every episode; --skip-damaged leaves the damaged ones out)"),
      damage(std::move(d)) {}

std::string damaged_summary(const std::vector<DamagedEpisode>& damaged) {
  if (damaged.empty()) return "";
  std::string s = "skipped " + std::to_string(damaged.size()) + " damaged episode" + (damaged.size() == 1 ? "" : "s") + ":";
  for (const DamagedEpisode& d : damaged) s += "\n  " + d.where + ": " + d.what;
  return s;
}

namespace {

// A label array must hold numbers in [0, 1]; the first that does not is named.
void check_unit_interval(const std::vector<float>& v, const char* name) {
  for (size_t t = 0; t < v.size(); ++t)
    if (!(v[t] >= 0.0f && v[t] <= 1.0f))
      throw RunError(std::string(name) + "[" + std::to_string(t) + "] is " + std::to_string(v[t]) + ", not a number in [0, 1]");
}

// The parts read for the summary, against the CRC each had when written.
void check_part(const EpisodeSummary& e, const std::string& name, const void* data, size_t bytes) {
  const auto it = e.part_checksums.find(name);
  if (it != e.part_checksums.end() && EpisodeChecksum::crc(data, bytes) != it->second)
    throw RunError("'" + name + "' does not match its checksum (changed or damaged since it was written)");
}

// One episode group of a shard, read and checked.
EpisodeSummary read_episode(const H5::Group& data, const std::string& group, const std::string& shard) {
  EpisodeSummary e;
  e.shard = shard;
  e.group = group;
  const std::string digits = e.group.rfind("demo_", 0) == 0 ? e.group.substr(5) : "";
  if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos)
    throw RunError("its group data/" + e.group + " is not named demo_N");
  e.index = std::stoi(digits);
  H5::Group demo = data.openGroup(e.group);
  const std::string of = e.group + " in '" + shard + "'";
  e.instruction = read_string_attr(demo, "instruction");
  e.failure_mode = read_string_attr(demo, "failure_mode");
  e.source = read_string_attr(demo, "source");
  e.object = read_string_attr(demo, "object");
  e.container = read_string_attr(demo, "container");
  e.events = parse_events(read_string_attr(demo, "events"), shard + ":" + e.group);
  if (demo.attrExists("curve_anchors")) e.curve_anchors = parse_anchors(read_string_attr(demo, "curve_anchors"), shard + ":" + e.group);
  unsigned long long seed = 0;
  demo.openAttribute("seed").read(H5::PredType::NATIVE_UINT64, &seed);
  e.seed = seed;
  if (demo.attrExists("appearance")) e.appearance = read_string_attr(demo, "appearance");
  if (demo.attrExists("branch_frame")) {
    long long k = -1;
    demo.openAttribute("branch_frame").read(H5::PredType::NATIVE_INT64, &k);
    e.branch_frame = static_cast<int>(k);
    if (demo.attrExists("branch_of")) e.branch_of = read_string_attr(demo, "branch_of");
  }
  // Datasets written before frame_dt was stored were all recorded at 20 Hz.
  if (demo.attrExists("frame_dt")) demo.openAttribute("frame_dt").read(H5::PredType::NATIVE_DOUBLE, &e.frame_dt);
  if (!(e.frame_dt > 0) || e.frame_dt > 60) throw RunError("its frame_dt is " + std::to_string(e.frame_dt) + " s");
  if (demo.attrExists("part_checksums")) {
    const EpisodeChecksum parts = EpisodeChecksum::from_parts(read_string_attr(demo, "part_checksums"), of);
    if (demo.attrExists("checksum") && parts.text() != read_string_attr(demo, "checksum"))
      throw RunError("its part_checksums do not combine to its checksum");
    e.part_checksums = parts.parts();
  }
  e.rewards = read_all<float>(demo, "rewards", H5::PredType::NATIVE_FLOAT, of);
  e.progress = read_all<float>(demo, "progress", H5::PredType::NATIVE_FLOAT, of);
  e.phases = read_all<std::int8_t>(demo, "phase", H5::PredType::NATIVE_INT8, of);
  e.frames = static_cast<int>(e.rewards.size());
  if (e.progress.size() != e.rewards.size() || e.phases.size() != e.rewards.size())
    throw RunError("it has " + std::to_string(e.rewards.size()) + " rewards but " + std::to_string(e.progress.size()) +
                   " progress values and " + std::to_string(e.phases.size()) + " phases");
  check_part(e, "rewards", e.rewards.data(), e.rewards.size() * sizeof(float));
  check_part(e, "progress", e.progress.data(), e.progress.size() * sizeof(float));
  check_part(e, "phase", e.phases.data(), e.phases.size());
  check_unit_interval(e.rewards, "rewards");
  check_unit_interval(e.progress, "progress");
  H5::Group obs = demo.openGroup("obs");
  const auto ee = read_all<float>(obs, "robot0_eef_pos", H5::PredType::NATIVE_FLOAT, of);
  const auto obj = read_all<float>(obs, "object_pos", H5::PredType::NATIVE_FLOAT, of);
  check_part(e, "obs/robot0_eef_pos", ee.data(), ee.size() * sizeof(float));
  check_part(e, "obs/object_pos", obj.data(), obj.size() * sizeof(float));
  for (size_t k = 0; k + 2 < ee.size(); k += 3) e.ee_positions.emplace_back(ee[k], ee[k + 1], ee[k + 2]);
  for (size_t k = 0; k + 2 < obj.size(); k += 3) e.object_positions.emplace_back(obj[k], obj[k + 1], obj[k + 2]);
  e.gripper = read_all<float>(obs, "robot0_gripper_qpos", H5::PredType::NATIVE_FLOAT, of);
  check_part(e, "obs/robot0_gripper_qpos", e.gripper.data(), e.gripper.size() * sizeof(float));
  for (hsize_t k = 0; k < obs.getNumObjs(); ++k) {
    const std::string n = obs.getObjnameByIdx(k);
    const std::string suffix = "_image";
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      e.cameras.push_back(n.substr(0, n.size() - suffix.size()));
  }
  return e;
}

}  // namespace

DatasetReader::DatasetReader(const std::string& dir, bool skip_damaged) : dir_(dir), skip_damaged_(skip_damaged) {
  std::vector<fs::path> shards;
  for (const std::string& f : shard_files(dir)) shards.push_back(f);
  if (shards.empty()) throw ConfigError("'" + dir + "' is not a DenseReward dataset (no data_*.hdf5 shards)");
  H5::Exception::dontPrint();
  auto damaged = [this](DamagedEpisode d) {
    if (!skip_damaged_) throw DamagedEpisodeError(std::move(d));
    damaged_.push_back(std::move(d));
  };
  for (const fs::path& p : shards) {
    std::vector<std::string> groups;
    std::unique_ptr<H5::H5File> f;
    std::unique_ptr<H5::Group> data;
    try {
      f = std::make_unique<H5::H5File>(p.string(), H5F_ACC_RDONLY);
      data = std::make_unique<H5::Group>(f->openGroup("data"));
      for (hsize_t i = 0; i < data->getNumObjs(); ++i) groups.push_back(data->getObjnameByIdx(i));
    } catch (const H5::Exception& ex) {
      damaged({"shard '" + p.string() + "'", "unreadable: " + hdf5_failure(ex)});
      continue;
    }
    for (const std::string& g : groups) {
      try {
        episodes_.push_back(read_episode(*data, g, p.string()));
      } catch (const H5::Exception& ex) {
        damaged({g + " in '" + p.string() + "'", "unreadable: " + hdf5_failure(ex)});
      } catch (const DamagedEpisodeError&) {
        throw;
      } catch (const RunError& ex) {
        damaged({g + " in '" + p.string() + "'", ex.what()});
      }
    }
  }
  std::sort(episodes_.begin(), episodes_.end(),
            [](const EpisodeSummary& a, const EpisodeSummary& b) { return a.index < b.index; });
}

DatasetReader::~DatasetReader() = default;

std::vector<Image> DatasetReader::images(const EpisodeSummary& e, const std::string& camera) const {
  std::vector<Image> out;
  try {
    H5::H5File f(e.shard, H5F_ACC_RDONLY);
    H5::DataSet d = f.openDataSet("data/" + e.group + "/obs/" + camera + "_image");
    hsize_t dims[4] = {0, 0, 0, 0};
    if (d.getSpace().getSimpleExtentNdims() != 4) throw RunError("'" + camera + "_image' is not (T, H, W, 3)");
    d.getSpace().getSimpleExtentDims(dims);
    if (dims[3] != 3 || dims[1] < 1 || dims[1] > 65536 || dims[2] < 1 || dims[2] > 65536)
      throw RunError("'" + camera + "_image' of " + e.group + " in '" + e.shard + "' is not (T, H, W, 3) with sides of 1..65536");
    const std::vector<unsigned char> all =
        read_checked(d, H5T_NATIVE_UINT8, "'" + camera + "_image' of " + e.group + " in '" + e.shard + "'");
    if (const auto it = e.part_checksums.find("obs/" + camera + "_image");
        it != e.part_checksums.end() && EpisodeChecksum::crc(all.data(), all.size()) != it->second)
      throw DamagedEpisodeError({e.group + " in '" + e.shard + "'", "its " + camera +
                                 " frames do not match their checksum (changed or damaged since they were written)"});
    const size_t frame = static_cast<size_t>(dims[1] * dims[2] * dims[3]);
    for (hsize_t t = 0; t < dims[0]; ++t) {
      Image im;
      im.height = static_cast<int>(dims[1]);
      im.width = static_cast<int>(dims[2]);
      im.channels = static_cast<int>(dims[3]);
      im.pixels.assign(all.begin() + static_cast<long>(t * frame), all.begin() + static_cast<long>((t + 1) * frame));
      out.push_back(std::move(im));
    }
  } catch (const H5::Exception& ex) {
    throw DamagedEpisodeError({e.group + " in '" + e.shard + "'", "its " + camera + " frames cannot be read: " + ex.getDetailMsg()});
  } catch (const DamagedEpisodeError&) {
    throw;
  } catch (const RunError& ex) {
    throw DamagedEpisodeError({e.group + " in '" + e.shard + "'", ex.what()});
  }
  return out;
}

StoredCamera DatasetReader::camera(const EpisodeSummary& e, const std::string& camera) const {
  const std::string where = "camera '" + camera + "' of " + e.group + " in '" + e.shard + "'";
  StoredCamera out;
  try {
    H5::H5File f(e.shard, H5F_ACC_RDONLY);
    const std::string base = "data/" + e.group + "/cameras/" + camera;
    if (!f.nameExists("data/" + e.group + "/cameras") || !f.nameExists(base))
      throw RunError(where + ": no stored parameters (datasets written before 2026-12-21 have none)");
    auto read = [&](const std::string& name, std::vector<hsize_t> want) {
      H5::DataSet d = f.openDataSet(base + "/" + name);
      const H5::DataSpace space = d.getSpace();
      std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
      space.getSimpleExtentDims(dims.data());
      if (dims.size() != want.size()) throw RunError(where + ": '" + name + "' has the wrong shape");
      for (size_t k = 0; k < dims.size(); ++k)
        if (want[k] != 0 && dims[k] != want[k]) throw RunError(where + ": '" + name + "' has the wrong shape");
      const std::vector<unsigned char> bytes = read_checked(d, H5T_NATIVE_DOUBLE, where);
      std::vector<double> v(bytes.size() / sizeof(double));
      std::memcpy(v.data(), bytes.data(), v.size() * sizeof(double));
      return v;
    };
    const std::vector<double> K = read("intrinsics", {3, 3});
    out.intrinsics.fx = K[0];
    out.intrinsics.cx = K[2];
    out.intrinsics.fy = K[4];
    out.intrinsics.cy = K[5];
    H5::Group g = f.openGroup(base);
    long long w = 0, h = 0;
    if (g.attrExists("width")) g.openAttribute("width").read(H5::PredType::NATIVE_INT64, &w);
    if (g.attrExists("height")) g.openAttribute("height").read(H5::PredType::NATIVE_INT64, &h);
    out.intrinsics.width = static_cast<int>(w);
    out.intrinsics.height = static_cast<int>(h);
    const std::vector<double> E = read("extrinsics", {0, 4, 4});
    for (size_t t = 0; t + 16 <= E.size(); t += 16) {
      Eigen::Matrix4d M;
      for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = E[t + static_cast<size_t>(i)];
      Pose p;
      p.matrix() = M;
      out.poses.push_back(p);
    }
  } catch (const H5::Exception& ex) {
    throw RunError("cannot read " + where + ": " + ex.getDetailMsg());
  }
  return out;
}

}  // namespace densereward
