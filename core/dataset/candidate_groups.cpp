#include "core/dataset/candidate_groups.h"

#include <H5Cpp.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/common/errors.h"
#include "core/dataset/hdf5_attrs.h"
#include "core/dataset/hdf5_safe_read.h"

namespace densereward {
namespace {

constexpr const char* kFormat = "densereward-candidate-groups-1";

template <class T>
void write_array(H5::Group& g, const std::string& name, const H5::PredType& type, const std::vector<T>& data,
                 const std::vector<hsize_t>& dims, bool compress) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList props;
  if (compress && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;  // one candidate per chunk (what read_checked reads)
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    props.setDeflate(1);
  }
  H5::DataSet d = g.createDataSet(name, type, space, props);
  if (!data.empty()) d.write(data.data(), type);
}

template <class T>
std::vector<T> read_array(const H5::Group& g, const std::string& name, const H5::PredType& type,
                          const std::string& where) {
  const std::vector<unsigned char> bytes = read_checked(g.openDataSet(name), type.getId(), where + " '" + name + "'");
  std::vector<T> out(bytes.size() / sizeof(T));
  std::copy(bytes.begin(), bytes.end(), reinterpret_cast<unsigned char*>(out.data()));
  return out;
}

template <class T>
T read_scalar(const H5::H5Object& obj, const std::string& name, const H5::PredType& type, const std::string& where) {
  if (!obj.attrExists(name)) throw RunError(where + " has no attribute '" + name + "'");
  T v{};
  obj.openAttribute(name).read(type, &v);
  return v;
}

// A group's regions as (K, V, 3) floats; empty when not recorded. Throws RunError when they are
// recorded for other candidates or cameras than the group has.
std::vector<float> flat_regions(const std::vector<std::vector<ImageRegion>>& regions, size_t K, size_t V,
                                const std::string& name, const std::string& where) {
  std::vector<float> out;
  if (regions.empty()) return out;
  if (regions.size() != K)
    throw RunError(where + ": " + name + " of " + std::to_string(regions.size()) + " candidates, not " + std::to_string(K));
  for (const auto& per : regions) {
    if (per.size() != V)
      throw RunError(where + ": " + name + " of " + std::to_string(per.size()) + " cameras, not " + std::to_string(V));
    for (const ImageRegion& r : per) out.insert(out.end(), {r.x, r.y, r.radius});
  }
  return out;
}

// The regions dataset `name` of a group when the file has it (empty otherwise), checked (K, V, 3).
std::vector<std::vector<ImageRegion>> read_regions(const H5::Group& g, const std::string& name, size_t K, size_t V,
                                                   const std::string& where) {
  std::vector<std::vector<ImageRegion>> out;
  if (!g.nameExists(name)) return out;
  H5::DataSet d = g.openDataSet(name);
  hsize_t dims[3] = {0, 0, 0};
  if (d.getSpace().getSimpleExtentNdims() != 3) throw RunError(where + ": '" + name + "' is not (K, V, 3)");
  d.getSpace().getSimpleExtentDims(dims);
  if (dims[0] != K || dims[1] != V || dims[2] != 3)
    throw RunError(where + ": '" + name + "' is (" + std::to_string(dims[0]) + ", " + std::to_string(dims[1]) + ", " +
                   std::to_string(dims[2]) + "), not (" + std::to_string(K) + ", " + std::to_string(V) + ", 3)");
  const std::vector<float> flat = read_array<float>(g, name, H5::PredType::NATIVE_FLOAT, where);
  if (flat.size() != K * V * 3) throw RunError(where + ": '" + name + "' holds fewer values than it claims");
  out.assign(K, std::vector<ImageRegion>(V));
  for (size_t i = 0; i < K * V; ++i) out[i / V][i % V] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

}  // namespace

std::string GroupShape::describe() const {
  std::ostringstream os;
  os << "cameras ";
  for (size_t i = 0; i < cameras.size(); ++i) os << (i ? "+" : "") << cameras[i];
  os << ", history " << history << ", stride " << history_stride << " s, " << size << " px";
  return os.str();
}

struct CandidateGroupWriter::Impl {
  H5::H5File file;
  H5::Group groups;
};

CandidateGroupWriter::CandidateGroupWriter(const std::string& path, const GroupShape& shape, const std::string& source)
    : impl_(std::make_unique<Impl>()), path_(path), shape_(shape) {
  try {
    H5::Exception::dontPrint();
    impl_->file = H5::H5File(path, H5F_ACC_TRUNC);
    H5::Group root = impl_->file.openGroup("/");
    hdf5::write_string_attr(root, "format", kFormat);
    hdf5::write_string_attr(root, "cameras", nlohmann::json(shape.cameras).dump());
    hdf5::write_scalar_attr(root, "history", H5::PredType::NATIVE_INT32, shape.history);
    hdf5::write_scalar_attr(root, "history_stride_s", H5::PredType::NATIVE_DOUBLE, shape.history_stride);
    hdf5::write_scalar_attr(root, "size", H5::PredType::NATIVE_INT32, shape.size);
    hdf5::write_string_attr(root, "source", source);
    impl_->groups = impl_->file.createGroup("groups");
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw RunError("cannot create candidate-group file '" + path + "': " + e.getDetailMsg());
  }
}

CandidateGroupWriter::~CandidateGroupWriter() {
  try {
    impl_->file.close();
  } catch (const H5::Exception&) {
    // Destructors must not throw; every group was flushed as it was written.
  }
}

void CandidateGroupWriter::write(const CandidateGroup& g) {
  const size_t K = g.labels.size();
  const int F = shape_.frames_per_candidate(), S = shape_.size;
  const std::string where = "'" + path_ + "' group " + std::to_string(groups_);
  if (K == 0 || g.distances.size() != K || g.scores.size() != K || g.frames.size() != K)
    throw RunError(where + ": " + std::to_string(K) + " labels, " + std::to_string(g.distances.size()) +
                   " distances, " + std::to_string(g.scores.size()) + " scores and " + std::to_string(g.frames.size()) +
                   " candidates' frames (all must be the same, and more than none)");
  const size_t V = shape_.cameras.size();
  const std::vector<float> objects = flat_regions(g.object_regions, K, V, "object regions", where);
  const std::vector<float> containers = flat_regions(g.container_regions, K, V, "container regions", where);
  const size_t per = static_cast<size_t>(S) * S * 3;
  std::vector<std::uint8_t> pixels;
  pixels.reserve(K * static_cast<size_t>(F) * per);
  for (const auto& frames : g.frames) {
    if (static_cast<int>(frames.size()) != F)
      throw RunError(where + ": a candidate has " + std::to_string(frames.size()) + " frames, the shape (" +
                     shape_.describe() + ") " + std::to_string(F));
    for (const Image& im : frames) {
      if (im.width != S || im.height != S || im.channels != 3 || im.pixels.size() != per)
        throw RunError(where + ": a frame is " + std::to_string(im.width) + " x " + std::to_string(im.height) + " x " +
                       std::to_string(im.channels) + ", not " + std::to_string(S) + " x " + std::to_string(S) +
                       " RGB");
      pixels.insert(pixels.end(), im.pixels.begin(), im.pixels.end());
    }
  }
  try {
    H5::Group group = impl_->groups.createGroup("group_" + std::to_string(groups_));
    hdf5::write_string_attr(group, "task", g.task);
    hdf5::write_string_attr(group, "instruction", g.instruction);
    hdf5::write_string_attr(group, "chooser", g.chooser);
    hdf5::write_scalar_attr(group, "seed", H5::PredType::NATIVE_UINT64, static_cast<unsigned long long>(g.seed));
    hdf5::write_scalar_attr(group, "episode", H5::PredType::NATIVE_INT32, g.episode);
    hdf5::write_scalar_attr(group, "step", H5::PredType::NATIVE_INT32, g.step);
    hdf5::write_scalar_attr(group, "chosen", H5::PredType::NATIVE_INT32, g.chosen);
    hdf5::write_scalar_attr(group, "frame_index", H5::PredType::NATIVE_INT32, g.frame_index);
    hdf5::write_scalar_attr(group, "episode_length", H5::PredType::NATIVE_INT32, g.episode_length);
    const auto k = static_cast<hsize_t>(K);
    write_array(group, "frames", H5::PredType::NATIVE_UINT8, pixels,
                {k, static_cast<hsize_t>(F), static_cast<hsize_t>(S), static_cast<hsize_t>(S), 3}, true);
    write_array(group, "labels", H5::PredType::NATIVE_FLOAT, g.labels, {k}, false);
    write_array(group, "distances", H5::PredType::NATIVE_FLOAT, g.distances, {k}, false);
    write_array(group, "scores", H5::PredType::NATIVE_FLOAT, g.scores, {k}, false);
    const auto v = static_cast<hsize_t>(V);
    if (!objects.empty()) write_array(group, "object_regions", H5::PredType::NATIVE_FLOAT, objects, {k, v, 3}, false);
    if (!containers.empty())
      write_array(group, "container_regions", H5::PredType::NATIVE_FLOAT, containers, {k, v, 3}, false);
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw RunError("cannot write " + where + ": " + e.getDetailMsg());
  }
  ++groups_;
}

CandidateGroupReader::CandidateGroupReader(const std::string& path) : path_(path) {
  H5::Exception::dontPrint();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError("'" + path + "': no such candidate-group file");
  bool hdf5 = false;
  try {
    hdf5 = H5::H5File::isHdf5(path.c_str());
  } catch (const H5::Exception&) {
    hdf5 = false;
  }
  if (!hdf5)
    throw ConfigError("'" + path + "' is not a candidate-group file (not HDF5; `densereward mpc --record-groups` writes them)");
  try {
    H5::H5File f(path, H5F_ACC_RDONLY);
    H5::Group root = f.openGroup("/");
    if (hdf5::read_string_attr(root, "format") != kFormat)
      throw ConfigError("'" + path + "' is not a candidate-group file (its format attribute is not '" + kFormat +
                        "'; `densereward mpc --record-groups` writes them)");
    const std::string where = "'" + path + "'";
    try {
      shape_.cameras = nlohmann::json::parse(hdf5::read_string_attr(root, "cameras")).get<std::vector<std::string>>();
    } catch (const nlohmann::json::exception& e) {
      throw RunError(where + ": its cameras attribute is not a list of names: " + e.what());
    }
    shape_.history = read_scalar<int>(root, "history", H5::PredType::NATIVE_INT32, where);
    shape_.history_stride = read_scalar<double>(root, "history_stride_s", H5::PredType::NATIVE_DOUBLE, where);
    shape_.size = read_scalar<int>(root, "size", H5::PredType::NATIVE_INT32, where);
    source_ = hdf5::read_string_attr(root, "source");
    if (shape_.cameras.empty() || shape_.history < 0 || shape_.history > 16 || !(shape_.history_stride > 0) ||
        shape_.size < 1 || shape_.size > 4096)
      throw RunError(where + ": its shape (" + shape_.describe() + ") is not one a recording makes");
    H5::Group groups = f.openGroup("groups");
    const size_t F = static_cast<size_t>(shape_.frames_per_candidate());
    for (hsize_t i = 0; i < groups.getNumObjs(); ++i) {
      const std::string name = groups.getObjnameByIdx(i);
      const std::string at = where + " group " + name;
      H5::Group gr = groups.openGroup(name);
      CandidateGroup g;
      g.task = hdf5::read_string_attr(gr, "task");
      g.instruction = hdf5::read_string_attr(gr, "instruction");
      g.chooser = hdf5::read_string_attr(gr, "chooser");
      g.seed = read_scalar<unsigned long long>(gr, "seed", H5::PredType::NATIVE_UINT64, at);
      g.episode = read_scalar<int>(gr, "episode", H5::PredType::NATIVE_INT32, at);
      g.step = read_scalar<int>(gr, "step", H5::PredType::NATIVE_INT32, at);
      g.chosen = read_scalar<int>(gr, "chosen", H5::PredType::NATIVE_INT32, at);
      if (gr.attrExists("frame_index")) g.frame_index = read_scalar<int>(gr, "frame_index", H5::PredType::NATIVE_INT32, at);
      if (gr.attrExists("episode_length"))
        g.episode_length = read_scalar<int>(gr, "episode_length", H5::PredType::NATIVE_INT32, at);
      g.labels = read_array<float>(gr, "labels", H5::PredType::NATIVE_FLOAT, at);
      g.distances = read_array<float>(gr, "distances", H5::PredType::NATIVE_FLOAT, at);
      g.scores = read_array<float>(gr, "scores", H5::PredType::NATIVE_FLOAT, at);
      hsize_t dims[5] = {0, 0, 0, 0, 0};
      H5::DataSet frames = gr.openDataSet("frames");
      if (frames.getSpace().getSimpleExtentNdims() != 5) throw RunError(at + ": 'frames' is not (K, F, S, S, 3)");
      frames.getSpace().getSimpleExtentDims(dims);
      const size_t K = g.labels.size();
      if (K == 0 || g.distances.size() != K || g.scores.size() != K || dims[0] != K || dims[1] != F ||
          dims[2] != static_cast<hsize_t>(shape_.size) || dims[3] != static_cast<hsize_t>(shape_.size) || dims[4] != 3)
        throw RunError(at + ": " + std::to_string(K) + " labels, " + std::to_string(g.distances.size()) +
                       " distances, " + std::to_string(g.scores.size()) + " scores, frames (" + std::to_string(dims[0]) +
                       ", " + std::to_string(dims[1]) + ", " + std::to_string(dims[2]) + ", " + std::to_string(dims[3]) +
                       ", " + std::to_string(dims[4]) + "): they do not fit one another or the file's shape (" +
                       shape_.describe() + ")");
      g.object_regions = read_regions(gr, "object_regions", K, shape_.cameras.size(), at);
      g.container_regions = read_regions(gr, "container_regions", K, shape_.cameras.size(), at);
      groups_.push_back(std::move(g));
      names_.push_back(name);
    }
  } catch (const H5::Exception& e) {
    throw RunError("cannot read candidate-group file '" + path + "': " + e.getDetailMsg());
  }
}

CandidateGroupReader::~CandidateGroupReader() = default;

std::vector<std::vector<Image>> CandidateGroupReader::frames(size_t k) const {
  const std::string at = "'" + path_ + "' group " + names_.at(k);
  std::vector<std::vector<Image>> out;
  try {
    H5::H5File f(path_, H5F_ACC_RDONLY);
    const std::vector<unsigned char> all =
        read_checked(f.openDataSet("groups/" + names_[k] + "/frames"), H5T_NATIVE_UINT8, at + " 'frames'");
    const int S = shape_.size, F = shape_.frames_per_candidate();
    const size_t per = static_cast<size_t>(S) * S * 3;
    const size_t K = groups_[k].labels.size();
    if (all.size() != K * static_cast<size_t>(F) * per) throw RunError(at + ": 'frames' holds fewer bytes than it claims");
    for (size_t c = 0; c < K; ++c) {
      auto& cand = out.emplace_back();
      for (int i = 0; i < F; ++i) {
        Image im;
        im.width = im.height = S;
        im.channels = 3;
        const auto begin = all.begin() + static_cast<long>((c * static_cast<size_t>(F) + static_cast<size_t>(i)) * per);
        im.pixels.assign(begin, begin + static_cast<long>(per));
        cand.push_back(std::move(im));
      }
    }
  } catch (const H5::Exception& e) {
    throw RunError("cannot read " + at + ": " + e.getDetailMsg());
  }
  return out;
}

}  // namespace densereward
