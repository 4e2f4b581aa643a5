// The Python bindings (pybind11): a thin front over the workflows, as the CLI is. Everything here
// converts; the work stays in the core. The `densereward` package (core/python/densereward/)
// wraps this module, `_densereward`, with the Gymnasium environment.
//   Config    a pipeline config with --set-style overrides, checked as `config check` does
//   Dataset   a dataset directory; episodes as dicts of numpy arrays, camera frames on demand
//   Scorer    any scorer plugin: score frames (numpy images) with or without privileged data
//   RlEnv     the environment core (core/rl/rl_env.h) Env wraps
// C++ errors arrive as Python exceptions with their message: ConfigError as densereward.ConfigError
// (a ValueError), RunError as densereward.RunError (a RuntimeError), std::invalid_argument as
// ValueError.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <memory>

#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"
#include "core/workflows/context.h"
#include "core/workflows/rl.h"

namespace py = pybind11;
using namespace densereward;

namespace {

// Plugin libraries are loaded by name first: this process may hold pip's torch, which cannot
// share it with the libtorch of the learned plugin (loaded only when a config names it).
std::unique_ptr<Context> make_context(std::vector<std::string> overrides, std::vector<std::string> plugin_paths) {
  auto ctx = std::make_unique<Context>(std::move(plugin_paths), std::move(overrides));
  ctx->named_first = true;
  return ctx;
}

template <class T>
py::array_t<T> array(const std::vector<T>& v) {
  // (Shape and strides spelled out: pybind11 2.10's array_t(count) gives a zero stride.)
  py::array_t<T> a(std::vector<py::ssize_t>{static_cast<py::ssize_t>(v.size())},
                   std::vector<py::ssize_t>{static_cast<py::ssize_t>(sizeof(T))});
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), v.size() * sizeof(T));
  return a;
}

py::array_t<float> vec3s(const std::vector<Vec3>& v) {
  py::array_t<float> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = static_cast<float>(v[i][k]);
  return a;
}

py::array_t<std::uint8_t> image_array(const Image& img) {
  py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(img.height), static_cast<py::ssize_t>(img.width),
                               static_cast<py::ssize_t>(img.channels)});
  if (!img.pixels.empty()) std::memcpy(a.mutable_data(), img.pixels.data(), img.pixels.size());
  return a;
}

// A (H, W, 3) uint8 array as an ImageView. A converted copy (another dtype or layout) is kept in
// `keep`, which must outlive the view.
ImageView image_view(const py::array& any, const char* what, std::vector<py::array>& keep) {
  auto a = py::array_t<std::uint8_t, py::array::c_style>::ensure(any);
  if (!a || a.ndim() != 3 || a.shape(2) != 3)
    throw std::invalid_argument(std::string(what) + ": an image is a (height, width, 3) uint8 array");
  keep.push_back(a);
  return {a.data(), static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)), 3, 0};
}

py::dict episode_dict(const EpisodeSummary& e) {
  py::dict d;
  d["group"] = e.group;
  d["index"] = e.index;
  d["instruction"] = e.instruction;
  d["failure_mode"] = e.failure_mode;
  d["source"] = e.source;
  d["seed"] = e.seed;
  d["frames"] = e.frames;
  d["frame_dt"] = e.frame_dt;
  d["object"] = e.object;
  d["container"] = e.container;
  d["cameras"] = e.cameras;
  d["appearance"] = e.appearance;  // JSON text ("" for a plain dataset of before 2026-12-21)
  d["rewards"] = array(e.rewards);
  d["progress"] = array(e.progress);
  d["phases"] = array(e.phases);
  d["gripper"] = array(e.gripper);
  d["ee_positions"] = vec3s(e.ee_positions);
  d["object_positions"] = vec3s(e.object_positions);
  py::list events;
  for (const Event& ev : e.events) {
    py::dict x;
    x["type"] = ev.type;
    x["frame"] = ev.frame;
    x["time"] = ev.time;
    x["detail"] = ev.detail;
    events.append(x);
  }
  d["events"] = events;
  return d;
}

py::array_t<float> floats(std::initializer_list<double> values, const VecX* head = nullptr) {
  std::vector<float> v;
  if (head != nullptr)
    for (Eigen::Index i = 0; i < head->size(); ++i) v.push_back(static_cast<float>((*head)[i]));
  for (double x : values) v.push_back(static_cast<float>(x));
  return array(v);
}

// The observation dict of densereward.Env (its observation_space says the same).
py::dict observation(const RlStep& s, const RlEnv& env) {
  const RlObservation& o = s.observation;
  py::dict d;
  VecX joints(o.joint_positions.size() + o.joint_velocities.size());
  joints << o.joint_positions, o.joint_velocities;
  d["joint_state"] = floats({o.gripper_opening}, &joints);
  const Quat& q = o.ee_orientation;
  d["ee_pose"] = floats({o.ee_position.x(), o.ee_position.y(), o.ee_position.z(), q.w(), q.x(), q.y(), q.z()});
  if (env.options().privileged) {
    const Quat& r = o.object_orientation;
    d["object_pose"] =
        floats({o.object_position.x(), o.object_position.y(), o.object_position.z(), r.w(), r.x(), r.y(), r.z()});
  }
  for (size_t c = 0; c < o.images.size(); ++c) d[py::str(env.cameras()[c])] = image_array(o.images[c]);
  return d;
}

py::dict info(const RlStep& s, const RlEnv& env) {
  py::dict d;
  d["task"] = env.task();
  d["instruction"] = env.instruction();
  d["phase"] = s.phase;
  d["progress"] = s.progress;
  py::list events;
  for (const RlEvent& e : s.events) events.append(py::make_tuple(e.type, e.detail));
  d["events"] = events;
  d["success"] = s.success;
  d["is_success"] = s.success;  // the key Stable-Baselines3's Monitor and callbacks read
  d["collision"] = s.collision;
  d["dropped"] = s.dropped;
  d["holding"] = s.holding;
  if (env.options().privileged) {
    const Vec3& c = s.container_position;
    d["container_position"] = floats({c.x(), c.y(), c.z()});
  }
  d["action_clipped"] = s.action_clipped;
  d["score"] = s.score ? py::cast(*s.score) : py::none();
  if (!s.physics_fault.empty()) d["physics_fault"] = s.physics_fault;
  d["step"] = s.step;
  return d;
}

// What a Python front holds of an environment: the context it was made in, then the session.
struct BoundEnv {
  std::unique_ptr<Context> ctx;
  std::unique_ptr<RlSession> session;
};

struct BoundScorer {
  std::unique_ptr<Context> ctx;
  PluginPtr<Scorer> scorer;
  std::string name;
};

// A config keeps the registry its plugin blocks point into.
struct BoundConfig {
  std::unique_ptr<Context> ctx;
  std::unique_ptr<PipelineConfig> config;
};

struct BoundDataset {
  std::unique_ptr<DatasetReader> reader;
};

}  // namespace

PYBIND11_MODULE(_densereward, m) {
  m.doc() = "DenseReward's C++ core (the densereward package wraps it)";
  m.attr("__version__") = DENSEREWARD_VERSION;  // the project's one version (CMakeLists.txt's project())
  static py::exception<ConfigError> config_error(m, "ConfigError", PyExc_ValueError);
  static py::exception<RunError> run_error(m, "RunError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ConfigError& e) {
      config_error(e.what());
    } catch (const RunError& e) {
      run_error(e.what());
    }
  });

  py::class_<BoundConfig>(m, "Config", "a pipeline config, checked, with every default filled in")
      .def(py::init([](const std::string& path, std::vector<std::string> overrides, std::vector<std::string> plugin_paths) {
             BoundConfig c{make_context(std::move(overrides), std::move(plugin_paths)), nullptr};
             c.config = std::make_unique<PipelineConfig>(c.ctx->load(path));
             return c;
           }),
           py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("plugin_paths") = std::vector<std::string>{})
      .def_property_readonly("source", [](const BoundConfig& c) { return c.config->source(); })
      .def_property_readonly("effective_yaml", [](const BoundConfig& c) { return c.config->effective_yaml(); })
      .def_property_readonly("digest", [](const BoundConfig& c) { return c.config->digest(); });

  py::class_<BoundDataset>(m, "Dataset",
                           "a dataset directory (its data_*.hdf5 shards); a damaged episode raises RunError naming "
                           "it, or with skip_damaged=True is left out and listed in .damaged")
      .def(py::init([](const std::string& dir, bool skip_damaged) {
             return BoundDataset{std::make_unique<DatasetReader>(dir, skip_damaged)};
           }),
           py::arg("dir"), py::arg("skip_damaged") = false)
      .def_property_readonly("damaged",
                             [](const BoundDataset& d) {
                               std::vector<std::pair<std::string, std::string>> out;
                               for (const DamagedEpisode& e : d.reader->damaged()) out.emplace_back(e.where, e.what);
                               return out;
                             })
      .def("__len__", [](const BoundDataset& d) { return d.reader->episodes().size(); })
      .def("__getitem__",
           [](const BoundDataset& d, py::ssize_t i) {
             const auto& eps = d.reader->episodes();
             const py::ssize_t n = static_cast<py::ssize_t>(eps.size());
             if (i < 0) i += n;
             if (i < 0 || i >= n) throw py::index_error("episode " + std::to_string(i) + " of " + std::to_string(n));
             return episode_dict(eps[static_cast<size_t>(i)]);
           })
      .def(
          "images",
          [](const BoundDataset& d, py::ssize_t i, const std::string& camera) {
            const auto& eps = d.reader->episodes();
            if (i < 0 || i >= static_cast<py::ssize_t>(eps.size())) throw py::index_error("no episode " + std::to_string(i));
            const EpisodeSummary& e = eps[static_cast<size_t>(i)];
            std::vector<Image> frames;
            {
              py::gil_scoped_release release;
              frames = d.reader->images(e, camera);
            }
            const int h = frames.empty() ? 0 : frames[0].height, w = frames.empty() ? 0 : frames[0].width;
            py::array_t<std::uint8_t> a({static_cast<py::ssize_t>(frames.size()), py::ssize_t{h}, py::ssize_t{w}, py::ssize_t{3}});
            std::uint8_t* out = a.mutable_data();
            for (const Image& f : frames) out = std::copy(f.pixels.begin(), f.pixels.end(), out);
            return a;
          },
          py::arg("episode"), py::arg("camera"), "every frame of one camera of an episode, (T, H, W, 3) uint8")
      .def(
          "camera",
          [](const BoundDataset& d, py::ssize_t i, const std::string& camera) {
            const auto& eps = d.reader->episodes();
            if (i < 0 || i >= static_cast<py::ssize_t>(eps.size())) throw py::index_error("no episode " + std::to_string(i));
            const StoredCamera c = d.reader->camera(eps[static_cast<size_t>(i)], camera);
            py::array_t<double> K({py::ssize_t{3}, py::ssize_t{3}});
            double* k = K.mutable_data();
            const double values[9] = {c.intrinsics.fx, 0, c.intrinsics.cx, 0, c.intrinsics.fy, c.intrinsics.cy, 0, 0, 1};
            std::copy(values, values + 9, k);
            py::array_t<double> E({static_cast<py::ssize_t>(c.poses.size()), py::ssize_t{4}, py::ssize_t{4}});
            double* e = E.mutable_data();
            for (const Pose& p : c.poses)
              for (int r = 0; r < 4; ++r)
                for (int col = 0; col < 4; ++col) *e++ = p.matrix()(r, col);
            py::dict out;
            out["intrinsics"] = K;
            out["extrinsics"] = E;
            out["width"] = c.intrinsics.width;
            out["height"] = c.intrinsics.height;
            return out;
          },
          py::arg("episode"), py::arg("camera"),
          "the camera as it drew the episode: intrinsics (3, 3) K in pixels, extrinsics (T, 4, 4) world_from_camera per "
          "frame (x right, y down, z forward), width, height");

  py::class_<BoundScorer>(m, "Scorer", "a scorer plugin; its keys as scorer.KEY=VALUE overrides")
      .def(py::init([](const std::string& name, std::vector<std::string> overrides, std::vector<std::string> plugin_paths) {
             BoundScorer s{make_context(std::move(overrides), std::move(plugin_paths)), nullptr, name};
             s.scorer = s.ctx->make_scorer(name);
             return s;
           }),
           py::arg("name"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("plugin_paths") = std::vector<std::string>{})
      .def_property_readonly("history_length", [](const BoundScorer& s) { return s.scorer->history_length(); })
      .def_property_readonly("history_stride", [](const BoundScorer& s) { return s.scorer->history_stride(); })
      .def_property_readonly("cameras", [](const BoundScorer& s) { return s.scorer->cameras(); })
      .def_property_readonly("needs_images", [](const BoundScorer& s) { return s.scorer->needs_images(); })
      .def_property_readonly("preferred_image_size", [](const BoundScorer& s) { return s.scorer->preferred_image_size(); })
      .def(
          "score",
          [](BoundScorer& s, const std::string& instruction, py::object current, std::vector<py::array> history,
             std::vector<std::pair<std::vector<py::array>, py::array>> more, std::optional<py::dict> privileged,
             int frame_index, int episode_length) {
            ScoreInput in;
            std::vector<py::array> keep;  // the arrays the views point into
            in.instruction = instruction;
            in.frame_index = frame_index;
            in.episode_length = episode_length;
            if (!current.is_none()) in.current = image_view(current.cast<py::array>(), "current", keep);
            for (const py::array& h : history) in.history.push_back(image_view(h, "history", keep));
            for (const auto& [hist, cur] : more) {
              CameraFrames f;
              for (const py::array& h : hist) f.history.push_back(image_view(h, "more history", keep));
              f.current = image_view(cur, "more current", keep);
              in.more.push_back(std::move(f));
            }
            PrivilegedFrame p;
            if (privileged) {
              const py::dict& d = *privileged;
              auto get = [&](const char* key, double fallback) { return d.contains(key) ? d[key].cast<double>() : fallback; };
              p.reward_label = get("reward_label", 0.0);
              p.progress = get("progress", p.reward_label);
              p.ee_object_distance = get("ee_object_distance", 0.0);
              p.object_container_distance = get("object_container_distance", 0.0);
              p.object_in_gripper = d.contains("object_in_gripper") && d["object_in_gripper"].cast<bool>();
              in.privileged = &p;
            }
            Result<double> r = Status::error("not scored");
            {
              py::gil_scoped_release release;
              r = s.scorer->score(in);
            }
            if (!r) throw RunError("scorer '" + s.name + "': " + r.message());
            return *r;
          },
          py::arg("instruction"), py::arg("current") = py::none(), py::arg("history") = std::vector<py::array>{},
          py::arg("more") = std::vector<std::pair<std::vector<py::array>, py::array>>{},
          py::arg("privileged") = std::nullopt, py::arg("frame_index") = 0, py::arg("episode_length") = 0,
          "the reward of one frame in [0, 1]; RunError with the scorer's reason when it cannot");

  py::class_<BoundEnv>(m, "RlEnv", "the environment core that densereward.Env wraps")
      .def(py::init([](const std::string& config, std::vector<std::string> overrides, std::vector<std::string> plugin_paths) {
             BoundEnv e{make_context(std::move(overrides), std::move(plugin_paths)), nullptr};
             e.session = std::make_unique<RlSession>(*e.ctx, config);
             return e;
           }),
           py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("plugin_paths") = std::vector<std::string>{})
      .def("reset",
           [](BoundEnv& e, std::uint64_t seed) {
             RlEnv& env = e.session->env();
             RlStep s;
             {
               py::gil_scoped_release release;
               s = env.reset(seed);
             }
             return py::make_tuple(observation(s, env), info(s, env));
           })
      .def("step",
           [](BoundEnv& e, const std::vector<double>& action) {
             RlEnv& env = e.session->env();
             RlStep s;
             {
               py::gil_scoped_release release;
               s = env.step(action);
             }
             return py::make_tuple(observation(s, env), s.reward, s.terminated, s.truncated, info(s, env));
           })
      .def_property_readonly("arm_dof", [](BoundEnv& e) { return e.session->env().arm_dof(); })
      .def_property_readonly("cameras", [](BoundEnv& e) { return e.session->env().cameras(); })
      .def_property_readonly("image_size", [](BoundEnv& e) { return e.session->env().options().image_size; })
      .def_property_readonly("privileged", [](BoundEnv& e) { return e.session->env().options().privileged; })
      .def_property_readonly("max_steps", [](BoundEnv& e) { return e.session->env().options().max_steps; })
      .def_property_readonly("control_hz", [](BoundEnv& e) { return e.session->env().options().control_hz; })
      .def_property_readonly("reward", [](BoundEnv& e) { return e.session->env().options().reward; })
      .def_property_readonly("physics", [](BoundEnv& e) { return e.session->physics_name(); })
      .def_property_readonly("ended", [](BoundEnv& e) { return e.session->env().ended(); });
}
