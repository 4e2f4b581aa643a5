#include "core/dataset/hdf5_writer.h"

#include <H5Cpp.h>

#include <vector>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/dataset/ee_actions.h"
#include "core/dataset/episode_checksum.h"
#include "core/dataset/hdf5_attrs.h"

namespace densereward {
namespace {

using hdf5::write_string_attr;
using hdf5::write_scalar_attr;

template <class T>
void dataset(EpisodeChecksum& sum, const std::string& prefix, H5::Group& g, const std::string& name,
             const H5::PredType& type, const std::vector<T>& data, std::vector<hsize_t> dims, bool compress = false) {
  sum.add(prefix + name, data.data(), data.size() * sizeof(T));
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList props;
  if (compress && dims[0] > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = 1;  // one frame per chunk: readers take frames one by one
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    props.setDeflate(1);  // level 1: several times faster than 4 for camera frames, nearly as small
  }
  H5::DataSet d = g.createDataSet(name, type, space, props);
  if (!data.empty()) d.write(data.data(), type);
}

// next_obs/<name>: a virtual dataset over obs/<name> one frame on (the last frame repeated, as
// robomimic's own conversion scripts do), so robomimic's default `load_next_obs` finds it without
// the frames being stored twice. Its source is named by its path in this file ("."), which stays
// true when the episode group is copied into a shard or a merged dataset under the same name.
void next_obs_view(H5::Group& next_obs, const std::string& obs_path, const std::string& name, const H5::DataType& type,
                   const std::vector<hsize_t>& dims) {
  const int rank = static_cast<int>(dims.size());
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  const hid_t view = H5Screate_simple(rank, dims.data(), nullptr);
  const hid_t source = H5Screate_simple(rank, dims.data(), nullptr);
  const std::string source_name = obs_path + "/" + name;
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  herr_t ok = 0;
  auto map = [&](hsize_t to, hsize_t from, hsize_t rows) {
    count[0] = rows;
    start[0] = to;
    ok |= H5Sselect_hyperslab(view, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    start[0] = from;
    ok |= H5Sselect_hyperslab(source, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
    ok |= H5Pset_virtual(dcpl, view, ".", source_name.c_str(), source);
  };
  if (dims[0] > 1) map(0, 1, dims[0] - 1);
  if (dims[0] > 0) map(dims[0] - 1, dims[0] - 1, 1);
  H5Sselect_all(view);
  const hid_t d = ok < 0 ? -1 : H5Dcreate2(next_obs.getId(), name.c_str(), type.getId(), view, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  H5Sclose(source);
  H5Sclose(view);
  H5Pclose(dcpl);
  if (d < 0) throw H5::GroupIException("next_obs", "cannot create the view next_obs/" + name);
  H5Dclose(d);
}

}  // namespace

std::string events_json(const EventLog& events) {
  Json list = Json::array();
  for (const Event& e : events.all())
    list.push_back(Json{{"type", e.type}, {"frame", e.frame}, {"time", e.time}, {"detail", e.detail}});
  return json_text(list);
}

std::string env_args_json(const std::string& config_digest, const std::string& source, double frame_hz) {
  // robomimic's environment metadata (env_name, type, env_kwargs; type 2 is its Gym kind) with the
  // action convention of `actions` in robosuite's controller terms, and the product's own keys.
  const Json limits = {kPositionScale, kPositionScale, kPositionScale, kRotationScale, kRotationScale, kRotationScale};
  Json negative = Json::array();
  for (const auto& v : limits) negative.push_back(-v.get<double>());
  const Json controller = {{"type", "OSC_POSE"},
                           {"input_max", 1},
                           {"input_min", -1},
                           {"output_max", limits},
                           {"output_min", negative},
                           {"control_delta", true},
                           {"frame", "world"},
                           {"gripper", {{"open", -1}, {"closed", 1}}}};
  const Json kwargs = {{"backend", source},
                       {"config_digest", config_digest},
                       {"control_freq", frame_hz},
                       {"controller_configs", controller},
                       {"joint_actions_key", "actions_joint"}};
  return json_text(Json{{"env_name", "densereward/PickPlace-v0"},
                        {"type", 2},
                        {"env_kwargs", kwargs},
                        {"config_digest", config_digest},
                        {"source", source}});
}

struct Hdf5ShardWriter::Impl {
  H5::H5File file;
  H5::Group data;
};

Hdf5ShardWriter::Hdf5ShardWriter(const std::string& path, const std::string& env_args)
    : impl_(std::make_unique<Impl>()), path_(path) {
  try {
    H5::Exception::dontPrint();
    H5::FileAccPropList access;
    access.setCore(1 << 20, false);  // in memory, grown a megabyte at a time, no backing file
    impl_->file = H5::H5File(path, H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
    impl_->data = impl_->file.createGroup("data");
    write_string_attr(impl_->data, "env_args", env_args);
    write_string_attr(impl_->data, "densereward_version", DENSEREWARD_VERSION);
    write_string_attr(impl_->data, "image_convention", kImageConvention);
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw RunError("cannot create dataset file '" + path + "': " + e.getDetailMsg());
  }
}

Hdf5ShardWriter::~Hdf5ShardWriter() {
  if (closed_) return;
  try {
    close();
  } catch (const RunError&) {
    // Destructors must not throw; close() reports the failure to a caller that asks.
  }
}

void Hdf5ShardWriter::close() {
  if (closed_) return;
  closed_ = true;
  std::vector<char> image;
  try {
    if (impl_->data.attrExists("total")) impl_->data.removeAttr("total");
    write_scalar_attr(impl_->data, "total", H5::PredType::NATIVE_INT64, static_cast<long long>(frames_));
    impl_->data.close();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    const ssize_t n = H5Fget_file_image(impl_->file.getId(), nullptr, 0);
    if (n < 0) throw RunError("cannot write '" + path_ + "': libhdf5 gave no file image");
    image.resize(static_cast<size_t>(n));
    if (H5Fget_file_image(impl_->file.getId(), image.data(), image.size()) != n)
      throw RunError("cannot write '" + path_ + "': libhdf5 gave no file image");
    impl_->file.close();
  } catch (const H5::Exception& e) {
    throw RunError("cannot write '" + path_ + "': " + e.getDetailMsg());
  }
  write_bytes_durable(path_, image.data(), image.size());
}

void Hdf5ShardWriter::write(int index, const EpisodeResult& ep, const std::string& digest, const PluginOrigin* mode) {
  const EpisodeRecord& r = ep.record;
  const auto T = static_cast<hsize_t>(r.frames.size());
  const hsize_t dof = T ? static_cast<hsize_t>(r.frames[0].joint_positions.size()) : 0;
  try {
    H5::Group demo = impl_->data.createGroup("demo_" + std::to_string(index));
    EpisodeChecksum sum;
    write_scalar_attr(demo, "num_samples", H5::PredType::NATIVE_INT64, static_cast<long long>(T));
    write_string_attr(demo, "instruction", r.instruction);
    write_string_attr(demo, "failure_mode", r.failure_mode);
    write_string_attr(demo, "source", r.source);
    write_scalar_attr(demo, "seed", H5::PredType::NATIVE_UINT64, static_cast<unsigned long long>(r.seed));
    write_scalar_attr(demo, "frame_dt", H5::PredType::NATIVE_DOUBLE, r.frame_dt);  // seconds between frames
    write_string_attr(demo, "config_digest", digest);
    if (mode != nullptr) {  // which plugin made it: a dataset never mixes two modes under one label
      write_string_attr(demo, "mode_plugin", mode->plugin);
      write_string_attr(demo, "mode_library", mode->library);
      write_string_attr(demo, "mode_library_sha256", mode->sha256);
    }
    write_string_attr(demo, "events", events_json(r.events));
    write_string_attr(demo, "curve_anchors", json_text(Json(ep.curve_anchors)));
    write_string_attr(demo, "notes", json_text(Json(ep.notes)));
    {  // where the container is and how large, for a validate() or a user measuring "missed the container"
      const Pose& c = r.container_pose;
      const Quat q(c.linear());
      write_string_attr(demo, "container_pose",
                        json_text(Json{{"position", {c.translation().x(), c.translation().y(), c.translation().z()}},
                                       {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}}));
      write_string_attr(demo, "container_size",
                        json_text(Json::array({ep.container_size.x(), ep.container_size.y(), ep.container_size.z()})));
      // The middle of the region it covers, in the world (its origin may lie elsewhere in an asset).
      const Vec3 centre = c * r.container_centre;
      write_string_attr(demo, "container_centre", json_text(Json::array({centre.x(), centre.y(), centre.z()})));
    }
    {
      Json phases = Json::array();
      for (int p = 0; p < kPhaseCount; ++p) phases.push_back(phase_name(static_cast<Phase>(p)));
      write_string_attr(demo, "phases", json_text(phases));
    }
    write_string_attr(demo, "object", ep.scene.target_kind);
    write_string_attr(demo, "container", ep.scene.container_kind);
    // What the appearance draw chose (textures, colours, materials, lights, cameras), as JSON.
    if (!ep.scene.appearance.empty()) write_string_attr(demo, "appearance", ep.scene.appearance);
    // A branch of an imported demonstration (core/demos/demo_branch.h): what it branched, and the
    // last frame it kept from it (frames 0..branch_frame are the demo's, the rest simulated).
    if (ep.branch_frame >= 0) {
      write_string_attr(demo, "branch_of", ep.branch_of);
      write_scalar_attr(demo, "branch_frame", H5::PredType::NATIVE_INT64, static_cast<long long>(ep.branch_frame));
    }
    // Each camera's pinhole model as it drew this episode: K (3 x 3, pixels, OpenCV's convention:
    // x right, y down, z forward, pixel centres at whole numbers) and per frame the camera's pose
    // in the world (4 x 4, world_from_camera). Cameras jittered per episode differ episode by episode.
    if (!ep.camera_intrinsics.empty()) {
      H5::Group cams = demo.createGroup("cameras");
      for (size_t c = 0; c < ep.camera_intrinsics.size() && c < ep.camera_names.size(); ++c) {
        const std::string& name = ep.camera_names[c];
        H5::Group g = cams.createGroup(name);
        const CameraIntrinsics& k = ep.camera_intrinsics[c];
        const std::vector<double> K{k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
        dataset(sum, "cameras/" + name + "/", g, "intrinsics", H5::PredType::NATIVE_DOUBLE, K, {3, 3});
        std::vector<double> poses;
        const auto& frames = ep.camera_poses[c];
        poses.reserve(frames.size() * 16);
        for (const Pose& p : frames)
          for (int r = 0; r < 4; ++r)
            for (int col = 0; col < 4; ++col) poses.push_back(p.matrix()(r, col));
        dataset(sum, "cameras/" + name + "/", g, "extrinsics", H5::PredType::NATIVE_DOUBLE, poses,
                {static_cast<hsize_t>(frames.size()), 4, 4});
        write_scalar_attr(g, "width", H5::PredType::NATIVE_INT64, static_cast<long long>(k.width));
        write_scalar_attr(g, "height", H5::PredType::NATIVE_INT64, static_cast<long long>(k.height));
      }
    }

    H5::Group obs = demo.createGroup("obs");
    for (size_t c = 0; c < ep.camera_names.size(); ++c) {
      const auto& imgs = ep.images[c];
      if (imgs.empty()) continue;
      const hsize_t h = static_cast<hsize_t>(imgs[0].height), w = static_cast<hsize_t>(imgs[0].width);
      std::vector<std::uint8_t> pixels;
      pixels.reserve(static_cast<size_t>(T * h * w * 3));
      for (const Image& im : imgs) pixels.insert(pixels.end(), im.pixels.begin(), im.pixels.end());
      dataset(sum, "obs/", obs, ep.camera_names[c] + "_image", H5::PredType::NATIVE_UINT8, pixels, {T, h, w, 3}, true);
    }
    std::vector<float> jp, jv, eef_pos, eef_quat, grip, obj_pos, obj_quat, object, actions, rewards, progress;
    std::vector<double> states;
    std::vector<std::int8_t> phase;
    std::vector<std::uint8_t> dones, contacts;
    const hsize_t adim = dof + 1;
    for (size_t t = 0; t < r.frames.size(); ++t) {
      const FrameRecord& f = r.frames[t];
      for (int i = 0; i < f.joint_positions.size(); ++i) jp.push_back(static_cast<float>(f.joint_positions[i]));
      for (int i = 0; i < f.joint_velocities.size(); ++i) jv.push_back(static_cast<float>(f.joint_velocities[i]));
      const Quat qe(f.ee_pose.linear()), qo(f.object_pose.linear());
      for (int i = 0; i < 3; ++i) eef_pos.push_back(static_cast<float>(f.ee_pose.translation()[i]));
      for (double v : {qe.x(), qe.y(), qe.z(), qe.w()}) eef_quat.push_back(static_cast<float>(v));
      grip.push_back(static_cast<float>(f.gripper_opening));
      for (int i = 0; i < 3; ++i) obj_pos.push_back(static_cast<float>(f.object_pose.translation()[i]));
      for (double v : {qo.x(), qo.y(), qo.z(), qo.w()}) obj_quat.push_back(static_cast<float>(v));
      for (int i = 0; i < 3; ++i) object.push_back(obj_pos[obj_pos.size() - 3 + static_cast<size_t>(i)]);
      for (int i = 0; i < 4; ++i) object.push_back(obj_quat[obj_quat.size() - 4 + static_cast<size_t>(i)]);
      for (int i = 0; i < 3; ++i) object.push_back(static_cast<float>(f.ee_pose.translation()[i] - f.object_pose.translation()[i]));
      for (hsize_t i = 0; i < adim; ++i)
        actions.push_back(static_cast<float>(static_cast<Eigen::Index>(i) < f.action.size() ? f.action[static_cast<Eigen::Index>(i)] : 0.0));
      rewards.push_back(static_cast<float>(f.reward));
      progress.push_back(static_cast<float>(f.progress));
      phase.push_back(static_cast<std::int8_t>(f.phase));
      dones.push_back(t + 1 == r.frames.size() ? 1 : 0);
      contacts.push_back(f.gripper_object_contact);
      contacts.push_back(f.object_table_contact);
      contacts.push_back(f.robot_scene_contact);
      for (int i = 0; i < f.joint_positions.size(); ++i) states.push_back(f.joint_positions[i]);
      for (int i = 0; i < f.joint_velocities.size(); ++i) states.push_back(f.joint_velocities[i]);
      states.push_back(f.gripper_opening);
      for (int i = 0; i < 3; ++i) states.push_back(f.object_pose.translation()[i]);
      for (double v : {qo.x(), qo.y(), qo.z(), qo.w()}) states.push_back(v);
    }
    dataset(sum, "obs/", obs, "robot0_joint_pos", H5::PredType::NATIVE_FLOAT, jp, {T, dof});
    dataset(sum, "obs/", obs, "robot0_joint_vel", H5::PredType::NATIVE_FLOAT, jv, {T, dof});
    dataset(sum, "obs/", obs, "robot0_eef_pos", H5::PredType::NATIVE_FLOAT, eef_pos, {T, 3});
    dataset(sum, "obs/", obs, "robot0_eef_quat", H5::PredType::NATIVE_FLOAT, eef_quat, {T, 4});
    dataset(sum, "obs/", obs, "robot0_gripper_qpos", H5::PredType::NATIVE_FLOAT, grip, {T, 1});
    dataset(sum, "obs/", obs, "object_pos", H5::PredType::NATIVE_FLOAT, obj_pos, {T, 3});
    dataset(sum, "obs/", obs, "object_quat", H5::PredType::NATIVE_FLOAT, obj_quat, {T, 4});
    dataset(sum, "obs/", obs, "object", H5::PredType::NATIVE_FLOAT, object, {T, 10});
    {
      H5::Group next_obs = demo.createGroup("next_obs");
      const std::string obs_path = "/data/demo_" + std::to_string(index) + "/obs";
      for (hsize_t k = 0; k < obs.getNumObjs(); ++k) {
        const std::string name = obs.getObjnameByIdx(k);
        H5::DataSet d = obs.openDataSet(name);
        const H5::DataSpace space = d.getSpace();
        std::vector<hsize_t> dims(static_cast<size_t>(space.getSimpleExtentNdims()));
        space.getSimpleExtentDims(dims.data());
        next_obs_view(next_obs, obs_path, name, d.getDataType(), dims);
      }
    }
    const EeActions ee = ee_delta_actions(r.frames);
    dataset(sum, "", demo, "actions", H5::PredType::NATIVE_FLOAT, ee.values, {T, 7});
    write_scalar_attr(demo, "actions_clipped_frames", H5::PredType::NATIVE_INT64, static_cast<long long>(ee.clipped_frames));
    dataset(sum, "", demo, "actions_joint", H5::PredType::NATIVE_FLOAT, actions, {T, adim});
    // A labelled demonstration's own actions as recorded (robosuite's controller input, its meaning
    // in the actions_source_info attribute: the recording's env_info), beside the product's.
    if (ep.source_actions.size() > 0) {
      if (static_cast<hsize_t>(ep.source_actions.rows()) != T)
        throw RunError("episode " + std::to_string(index) + ": " + std::to_string(ep.source_actions.rows()) +
                       " recorded actions for " + std::to_string(T) + " frames");
      std::vector<double> recorded;
      for (Eigen::Index t = 0; t < ep.source_actions.rows(); ++t)
        for (Eigen::Index j = 0; j < ep.source_actions.cols(); ++j) recorded.push_back(ep.source_actions(t, j));
      dataset(sum, "", demo, "actions_source", H5::PredType::NATIVE_DOUBLE, recorded,
              {T, static_cast<hsize_t>(ep.source_actions.cols())});
      write_string_attr(demo, "actions_source_info", ep.source_actions_info);
    }
    dataset(sum, "", demo, "rewards", H5::PredType::NATIVE_FLOAT, rewards, {T});
    dataset(sum, "", demo, "dones", H5::PredType::NATIVE_UINT8, dones, {T});
    dataset(sum, "", demo, "states", H5::PredType::NATIVE_DOUBLE, states, {T, 2 * dof + 8});
    dataset(sum, "", demo, "phase", H5::PredType::NATIVE_INT8, phase, {T});
    dataset(sum, "", demo, "progress", H5::PredType::NATIVE_FLOAT, progress, {T});
    dataset(sum, "", demo, "contacts", H5::PredType::NATIVE_UINT8, contacts, {T, 3});
    // What a reader gets back for each attribute the checksum covers (an empty string is stored
    // as one space).
    auto stored = [](const std::string& v) { return v.empty() ? std::string(" ") : v; };
    const std::string events = events_json(r.events);
    for (const auto& [name, value] : {std::pair<const char*, std::string>{"@instruction", stored(r.instruction)},
                                      {"@failure_mode", stored(r.failure_mode)},
                                      {"@source", stored(r.source)},
                                      {"@events", stored(events)}})
      sum.add(name, value.data(), value.size());
    const unsigned long long seed = r.seed;
    sum.add("@seed", &seed, sizeof(seed));
    write_string_attr(demo, "checksum", sum.text());
    write_string_attr(demo, "part_checksums", sum.parts_text());
  } catch (const H5::Exception& e) {
    throw RunError("cannot write episode demo_" + std::to_string(index) + " to '" + path_ + "': " +
                   e.getDetailMsg() + " (is the disk full?)");
  }
  ++episodes_;
  frames_ += static_cast<long>(T);
}

}  // namespace densereward
