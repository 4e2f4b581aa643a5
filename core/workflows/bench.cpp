#include "core/workflows/bench.h"

#include <fcntl.h>
#include <sched.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "core/common/json.h"
#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/seed_hash.h"
#include "core/common/stopwatch.h"
#include "core/config/pipeline_config.h"
#include "core/episode/episode_options.h"
#include "core/mpc/mpc_runner.h"
#include "core/pipeline/source_comparison.h"
#include "core/workflows/mpc.h"
#include "core/workflows/rl.h"
#include "core/scene/world_factory.h"
#include "densereward/physics_backend.h"
#include "densereward/renderer.h"

extern char** environ;

namespace fs = std::filesystem;
using json = densereward::Json;  // ordered: keys stay in the order they are set

namespace densereward {
namespace {

using Clock = SteadyClock;

struct Child {
  int code = 0;
  double wall = 0, peak_mb = 0;
  json stats;
};

// Runs `densereward ARGS...` (`exe`: the context's worker executable) with its output in `log`, on the first `cores`
// CPUs (0: wherever the system puts it); reads its stats.json.
// `accept_failure`: a child that exits non-zero after writing its stats.json is a result (an object
// of the library sweep that no attempt could pick), not an error of the benchmark.
Child run_child(const std::string& exe, const std::vector<std::string>& args, const fs::path& out_dir,
                const fs::path& log, int cores, bool accept_failure = false) {
  // The child inherits this process's CPU affinity: narrow it for the spawn, then restore.
  cpu_set_t saved, pinned;
  const bool pin = cores > 0 && ::sched_getaffinity(0, sizeof(saved), &saved) == 0 && cores <= CPU_COUNT(&saved);
  if (pin) {
    CPU_ZERO(&pinned);
    for (int cpu = 0, taken = 0; cpu < CPU_SETSIZE && taken < cores; ++cpu)
      if (CPU_ISSET(cpu, &saved)) {
        CPU_SET(cpu, &pinned);
        ++taken;
      }
    ::sched_setaffinity(0, sizeof(pinned), &pinned);
  }
  std::vector<std::string> argv{exe};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c;
  for (auto& a : argv) c.push_back(a.data());
  c.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const auto t0 = Clock::now();
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, c.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (pin) ::sched_setaffinity(0, sizeof(saved), &saved);
  if (rc != 0) throw RunError("cannot start a child densereward process: " + std::string(std::strerror(rc)));
  int status = 0;
  rusage usage{};
  if (::wait4(pid, &status, 0, &usage) < 0) throw RunError("cannot wait for the child densereward process");
  Child out;
  out.wall = seconds_since(t0);
  out.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  out.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  std::error_code ec;
  if (out.code != 0 && !(accept_failure && fs::exists(out_dir / "stats.json", ec)))
    throw RunError("benchmark run failed (exit " + std::to_string(out.code) + "); see '" + log.string() + "'");
  std::ifstream in(out_dir / "stats.json");
  out.stats = json::parse(in);
  return out;
}

std::string fmt(double v, int digits = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

// The engine's stepping and the renderer alone, on the scene of seed 1.
struct Alone {
  double step_s = 0, render_s = 0;
  int width = 0, height = 0;
};

Alone engine_and_renderer_alone(Context& ctx, const PipelineConfig& cfg, const BenchOptions& o) {
  PluginRegistry& registry = ctx.registry();
  WorldFactory factory(cfg.world());
  const ConfigBlock& pb = cfg.require("physics");
  const ConfigBlock& rb = cfg.require("renderer");
  auto physics = registry.create<PhysicsBackend>(*pb.factory, pb.params);
  auto renderer = registry.create<Renderer>(*rb.factory, rb.params);
  SceneInstance scene;
  const WorldSpec world = factory.make(1, scene);
  if (Status s = physics->build(world); !s) throw RunError("physics build: " + s.message());
  physics->set_joint_targets(world.robot.home, VecX::Zero(world.robot.home.size()));
  physics->set_gripper(factory.kinematics().max_opening(), 10.0);
  const int per_control = factory.steps_per_control();
  const int controls = std::max(1, o.steps / per_control);
  Alone a;
  auto t0 = Clock::now();
  for (int i = 0; i < controls; ++i)
    if (Status s = physics->step(per_control); !s) throw RunError("physics step: " + s.message());
  a.step_s = seconds_since(t0) / (controls * per_control);
  // Rendering over the scenes of seeds 1-8 (an appearance draw differs scene by scene: textures,
  // lights and shadows), each drawn as it rests at the start.
  constexpr int kSceneSeeds = 8;
  double render_s = 0;
  int renders = 0;
  for (int k = 1; k <= kSceneSeeds; ++k) {
    SceneInstance sk;
    const WorldSpec wk = k == 1 ? world : factory.make(static_cast<std::uint64_t>(k), sk);
    if (k > 1)
      if (Status s = physics->build(wk); !s) throw RunError("physics build: " + s.message());
    const std::vector<CameraSpec>& cams = k == 1 ? scene.cameras : sk.cameras;
    std::vector<Pose> links, bodies;
    physics->poses(links, bodies);
    if (Status s = renderer->build(wk, cams); !s) throw RunError("renderer build: " + s.message());
    Image image;
    const int n = static_cast<int>(cams.size());
    for (int c = 0; c < n; ++c) (void)renderer->render(links, bodies, c, image, nullptr);  // warm up
    const int count = std::max(1, o.renders / kSceneSeeds);
    t0 = Clock::now();
    for (int i = 0; i < count; ++i)
      if (Status s = renderer->render(links, bodies, i % n, image, nullptr); !s) throw RunError("render: " + s.message());
    render_s += seconds_since(t0);
    renders += count;
  }
  a.render_s = render_s / renders;
  a.width = factory.cameras().front().width;
  a.height = factory.cameras().front().height;
  return a;
}

// The pipeline per mode, one worker, against the steps and renders its episodes needed.
json pipeline_per_mode(const std::string& exe, const PipelineConfig& cfg, const std::vector<std::string>& common,
                       const BenchOptions& o, const Alone& alone, const Log& log) {
  const fs::path out(o.out_dir);
  json per_mode = json::array();
  for (const ConfigBlock& b : cfg.slot_list("modes")) {
    const std::string m = b.label();
    const fs::path dir = out / ("mode_" + m);
    std::vector<std::string> args = common;
    args.insert(args.end(), {"--modes", m, "--episodes-per-mode", std::to_string(o.episodes_per_mode), "--workers", "1",
                             "--out", dir.string()});
    if (log) log("bench: pipeline, mode " + m + " ...");
    const Child c = run_child(exe, args, dir, out / ("mode_" + m + ".log"), 1);
    const json& s = c.stats;
    const double wall = s.at("wall_seconds").get<double>();
    const double raw = s.at("steps").get<double>() * alone.step_s + s.at("renders").get<double>() * alone.render_s;
    per_mode.push_back({{"mode", m},
                        {"accepted", s.at("episodes")},
                        {"attempts", s.at("attempts")},
                        {"wall_seconds", wall},
                        {"accepted_per_second", s.at("episodes").get<double>() / wall},
                        {"steps", s.at("steps")},
                        {"renders", s.at("renders")},
                        {"steps_and_renders_alone_seconds", raw},
                        {"wall_over_alone", raw > 0 ? wall / raw : 0.0},
                        {"peak_mb", c.peak_mb}});
  }
  return per_mode;
}

// `generate` over every mode with 1..N workers.
json worker_scaling(const std::string& exe, const std::vector<std::string>& common, const BenchOptions& o,
                    const Alone& alone, const Log& log) {
  const fs::path out(o.out_dir);
  json scaling = json::array();
  double base = 0;
  for (const int w : o.workers) {
    const fs::path dir = out / ("workers_" + std::to_string(w));
    std::vector<std::string> args = common;
    args.insert(args.end(), {"--episodes-per-mode", std::to_string(o.episodes_per_mode), "--workers", std::to_string(w),
                             "--out", dir.string()});
    if (log) log("bench: generate, " + std::to_string(w) + " worker(s) ...");
    const Child c = run_child(exe, args, dir, out / ("workers_" + std::to_string(w) + ".log"), o.pin ? w : 0);
    const double wall = c.stats.at("wall_seconds").get<double>();
    const double rate = c.stats.at("episodes").get<double>() / wall;
    if (base == 0) base = rate;
    const double raw =
        c.stats.at("steps").get<double>() * alone.step_s + c.stats.at("renders").get<double>() * alone.render_s;
    scaling.push_back({{"workers", w},
                       {"accepted", c.stats.at("episodes")},
                       {"wall_seconds", wall},
                       {"accepted_per_second", rate},
                       {"speedup", rate / base},
                       {"wall_over_alone", raw > 0 ? wall * w / raw : 0.0},
                       {"peak_mb", c.peak_mb},
                       {"peak_mb_per_worker", c.peak_mb / w}});
  }
  return scaling;
}

std::string bench_markdown(const std::string& file, const json& report, const Alone& alone, const BenchOptions& o) {
  std::ostringstream md;
  md << "# densereward bench: " << file << " (" << report["source"].get<std::string>() << ", "
     << report["cpu_cores"].get<unsigned>() << " cores, LP_NUM_THREADS=" << report["lp_num_threads"].get<std::string>()
     << ")\n\n"
     << "| engine and renderer alone | figure |\n|---|---|\n"
     << "| physics step, scene of seed 1 | " << fmt(1e6 * alone.step_s) << " us (" << fmt(1.0 / alone.step_s, 0)
     << " steps/s) |\n"
     << "| render one " << alone.width << "x" << alone.height << " image | " << fmt(1e3 * alone.render_s) << " ms ("
     << fmt(1.0 / alone.render_s, 0) << " images/s) |\n\n"
     << "| mode (1 worker) | accepted | attempts | wall (s) | accepted/s | steps | renders | steps + renders alone (s) | "
        "wall / alone | peak MB |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& r : report["modes"])
    md << "| " << r["mode"].get<std::string>() << " | " << r["accepted"] << " | " << r["attempts"] << " | "
       << fmt(r["wall_seconds"]) << " | " << fmt(r["accepted_per_second"], 3) << " | " << r["steps"] << " | "
       << r["renders"] << " | " << fmt(r["steps_and_renders_alone_seconds"]) << " | " << fmt(r["wall_over_alone"]) << "x | "
       << fmt(r["peak_mb"], 0) << " |\n";
  md << "\n| generate, all modes" << (o.pin ? ", N workers on N cores" : "")
     << " | accepted | wall (s) | accepted/s | speedup | wall x workers / alone | peak MB | "
        "peak MB per worker |\n|---|---|---|---|---|---|---|---|\n";
  for (const json& r : report["workers"])
    md << "| " << r["workers"] << " worker(s) | " << r["accepted"] << " | " << fmt(r["wall_seconds"]) << " | "
       << fmt(r["accepted_per_second"], 3) << " | " << fmt(r["speedup"]) << "x | " << fmt(r["wall_over_alone"]) << "x | "
       << fmt(r["peak_mb"], 0) << " | " << fmt(r["peak_mb_per_worker"], 0) << " |\n";
  md << "\n`wall / alone`: the run's wall time over the time its physics steps and renders take alone (the engine "
        "and renderer figures above times the counts the run reports). Pipeline runs write HDF5"
     << (o.previews ? " and previews" : " (no previews)") << "; each per-mode run is pinned to one core"
     << (o.pin ? ", each N-worker run to N cores (its writer thread shares them)" : "") << ".\n";
  return md.str();
}

// A scorer that costs nothing but asks for what a model would: its cameras at its input size and
// two history frames (or no images at all), so that MPC's decision steps are timed without one.
class FreeScorer final : public Scorer {
 public:
  FreeScorer(std::vector<std::string> cameras, int size, bool images)
      : cameras_(std::move(cameras)), size_(size), images_(images) {}
  [[nodiscard]] int history_length() const override { return images_ ? 2 : 0; }
  [[nodiscard]] std::vector<std::string> cameras() const override { return cameras_; }
  [[nodiscard]] bool needs_images() const override { return images_; }
  [[nodiscard]] int preferred_image_size() const override { return size_; }
  Result<double> score(const ScoreInput&) override { return 0.5; }

 private:
  std::vector<std::string> cameras_;
  int size_;
  bool images_;
};

// MPC decision steps (28 candidates) of configs/mpc.yaml-like configs, without a scorer, for
// the inputs scorers ask for, on 1..N lanes.
BenchReport bench_mpc(Context& ctx, const std::string& file, const BenchOptions& o, const Log& log) {
  PipelineConfig cfg = ctx.load(file);
  PluginRegistry& registry = ctx.registry();
  WorldFactory factory(cfg.world());
  MpcOptions mo = mpc_options(cfg.require("mpc").extras);
  mo.steps = o.mpc_steps;
  const EpisodeOptions eo = episode_options(cfg.require("episode").extras);
  const ConfigBlock& pb = cfg.require("physics");
  std::vector<std::string> all_cameras;
  for (const CameraSpec& c : factory.cameras()) all_cameras.push_back(c.name);
  struct Case {
    std::string what;
    std::unique_ptr<FreeScorer> scorer;
  };
  std::vector<Case> cases;
  cases.push_back({"one camera at its full size (" + mo.camera + ")",
                   std::make_unique<FreeScorer>(std::vector<std::string>{mo.camera}, 0, true)});
  if (all_cameras.size() > 1)
    cases.push_back({"model v2's input: every camera at 96 px", std::make_unique<FreeScorer>(all_cameras, 96, true)});
  cases.push_back({"no images (oracle, baselines)", std::make_unique<FreeScorer>(std::vector<std::string>{}, 0, false)});
  json rows = json::array();
  std::ostringstream md;
  md << "# densereward bench: MPC decision steps of " << file << " (" << pb.plugin << ", "
     << std::thread::hardware_concurrency() << " cores, LP_NUM_THREADS=" << std::getenv("LP_NUM_THREADS") << ")\n\n"
     << "One episode of " << mo.steps << " decision steps (28 candidates each, task " << mo.tasks.front()
     << "), without a scorer: the rollouts, their renders at the scorer's input and executing the chosen one.\n\n"
     << "| input | lanes | ms per decision (wall) | ms x lanes (per core) | physics | render | labels | IK + restore |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (Case& c : cases)
    for (const int lanes : o.workers) {
      const OwnedLanes l = make_lanes(registry, cfg, lanes);
      MpcRunner runner(factory, mo, eo, l.lanes, l.video.get(), pb.plugin);
      if (log) log("bench: MPC, " + c.what + ", " + std::to_string(lanes) + " lane(s) ...");
      (void)runner.run(mo.tasks.front(), derive_seed(kMpcSeedDomain, mo.seed, 0, 0), c.scorer.get());
      const MpcTimes& t = runner.times();
      const double per = t.decisions ? 1000.0 / t.decisions : 0.0;
      const double wall = per * (t.rollout_wall + t.execute_wall);
      md << "| " << c.what << " | " << lanes << " | " << fmt(wall, 1) << " | " << fmt(wall * lanes, 1) << " | "
         << fmt(per * t.physics, 1) << " | " << fmt(per * t.render, 1) << " | " << fmt(per * t.labelling, 1) << " | "
         << fmt(per * (t.ik + t.restore), 1) << " |\n";
      rows.push_back({{"input", c.what}, {"lanes", lanes}, {"ms_per_decision", wall}, {"ms_per_decision_per_core", wall * lanes},
                      {"physics_ms", per * t.physics}, {"render_ms", per * t.render}, {"labels_ms", per * t.labelling},
                      {"ik_restore_ms", per * (t.ik + t.restore)}});
    }
  md << "\nphysics, render, labels, IK + restore: summed over the lanes (CPU time, roughly).\n";
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + o.out_dir + "': " + ec.message());
  write_file_atomic((out / "bench_mpc.md").string(), md.str());
  write_file_atomic((out / "bench_mpc.json").string(), json_text(json{{"config", file}, {"rows", rows}}, 2) + "\n");
  return {md.str() + "\nwrote bench_mpc.md and bench_mpc.json to " + o.out_dir + "\n", 0, ""};
}

// RL environment steps per second (core/rl/rl_env.h) of an rl: section as configured (images,
// reward, scorer: --set rl.KEY / scorer.KEY), in this process on one core. The actions are a fixed
// smooth sequence, a_i(t) = sin(0.1 t + 1.3 i) (tests/bench/rl_env_bench.py runs the same loop
// through Python, for the binding's overhead); the episode after episode k plays the scene of seed k + 1.
BenchReport bench_rl(Context& ctx, const std::string& file, const BenchOptions& o) {
  RlSession session(ctx, file);
  RlEnv& env = session.env();
  using Clock = std::chrono::steady_clock;
  std::uint64_t episode = 0;
  int resets = 0;
  env.reset(episode);
  double reset_s = 0;
  std::vector<double> a(4);
  const auto t0 = Clock::now();
  for (int t = 0; t < o.rl_steps; ++t) {
    for (int i = 0; i < 4; ++i) a[static_cast<size_t>(i)] = std::sin(0.1 * t + 1.3 * i);
    const RlStep s = env.step(a);
    if (s.terminated || s.truncated) {
      const auto r0 = Clock::now();
      env.reset(++episode);
      reset_s += std::chrono::duration<double>(Clock::now() - r0).count();
      ++resets;
    }
  }
  const double total = std::chrono::duration<double>(Clock::now() - t0).count();
  const double sps = o.rl_steps / total;
  const RlEnvOptions& ro = env.options();
  std::ostringstream md;
  md << "# densereward bench --rl: " << file << " (" << session.physics_name() << ", reward " << ro.reward
     << (ro.reward == "sparse" ? std::string() : " with scorer " + ro.scorer) << ", cameras "
     << (ro.cameras.empty() ? std::string("none") : std::to_string(ro.cameras.size()) + " at " + std::to_string(ro.image_size) + " px")
     << ", " << ro.control_hz << " Hz)\n\n"
     << "| env steps | resets | seconds | steps per second | of which resets (s) |\n|---|---|---|---|---|\n"
     << "| " << o.rl_steps << " | " << resets << " | " << fmt(total, 2) << " | " << fmt(sps, 1) << " | " << fmt(reset_s, 2)
     << " |\n";
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + o.out_dir + "': " + ec.message());
  write_file_atomic((out / "bench_rl.md").string(), md.str());
  write_file_atomic((out / "bench_rl.json").string(),
                    json_text(json{{"config", file}, {"steps", o.rl_steps}, {"resets", resets}, {"seconds", total},
                                   {"steps_per_second", sps}, {"reset_seconds", reset_s}, {"rl", rl_env_table().json(ro)}},
                              2) +
                        "\n");
  return {md.str() + "\nwrote bench_rl.md and bench_rl.json to " + o.out_dir + "\n", 0, ""};
}

// The library sweep: `generate` of N success episodes for every object of the config's library, one
// object at a time (scene.objects set to it), and the share of attempts each one turned into an
// accepted episode, with its commonest rejection.
BenchReport bench_library(Context& ctx, const std::string& file, const BenchOptions& o, const Log& log) {
  PipelineConfig cfg = ctx.load(file);
  bool has_success = false;
  for (const ConfigBlock& b : cfg.slot_list("modes")) has_success = has_success || b.plugin == "success";
  if (!has_success) throw ConfigError(file + ": bench --library generates success episodes; 'modes' has no success mode");
  const WorldFactory factory(cfg.world());
  const ObjectLibrary& library = factory.library();
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + o.out_dir + "': " + ec.message());
  std::vector<std::string> common{"generate", file, "--overwrite", "--no-previews", "--modes", "success"};
  for (const auto& p : ctx.plugin_paths()) common.insert(common.end(), {"--plugin-path", p});
  for (const auto& s : ctx.override_texts()) common.insert(common.end(), {"--set", s});
  const int workers = o.workers.empty() ? 1 : *std::max_element(o.workers.begin(), o.workers.end());
  const std::vector<std::string> names = library.object_names();
  json rows = json::array();
  long accepted_total = 0;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& name = names[i];
    const fs::path dir = out / ("object_" + name);
    std::vector<std::string> args = common;
    args.insert(args.end(), {"--episodes-per-mode", std::to_string(o.library_episodes), "--workers", std::to_string(workers),
                             "--set", "scene.objects=[" + name + "]", "--out", dir.string()});
    if (log) log("bench: library " + std::to_string(i + 1) + "/" + std::to_string(names.size()) + ", " + name + " ...");
    const Child c = run_child(ctx.worker_executable, args, dir, out / ("object_" + name + ".log"), 0, true);
    const json& st = c.stats;
    const long accepted = st.at("episodes").get<long>(), attempts = st.at("attempts").get<long>();
    accepted_total += accepted;
    const std::string commonest = most_common_rejection(st).first;
    const LibraryItem& item = library.object(name, "scene.objects");
    rows.push_back({{"object", name},
                    {"display_name", item.display_name},
                    {"mass_kg", item.inertial.mass},
                    {"accepted", accepted},
                    {"attempts", attempts},
                    {"acceptance", attempts > 0 ? json(static_cast<double>(accepted) / attempts) : json(nullptr)},
                    {"commonest_rejection", commonest},
                    {"wall_seconds", c.wall}});
  }
  std::ostringstream md;
  md << "# densereward bench --library: " << file << " (" << cfg.require("physics").plugin << ", " << names.size()
     << " objects of " << library.source() << ", " << o.library_episodes << " success episode(s) each)\n\n"
     << "| object | display name | mass (kg) | accepted | attempts | acceptance | commonest rejection |\n"
     << "|---|---|---|---|---|---|---|\n";
  std::vector<std::string> below;
  for (const json& r : rows) {
    const bool rated = !r["acceptance"].is_null();
    md << "| " << r["object"].get<std::string>() << " | " << r["display_name"].get<std::string>() << " | "
       << fmt(r["mass_kg"].get<double>(), 3) << " | " << r["accepted"] << " | " << r["attempts"] << " | "
       << (rated ? fmt(r["acceptance"].get<double>(), 2) : std::string("n/a")) << " | "
       << r["commonest_rejection"].get<std::string>() << " |\n";
    if (!rated || r["acceptance"].get<double>() < 0.5) below.push_back(r["object"].get<std::string>());
  }
  md << "\nObjects below 50% acceptance: " << (below.empty() ? std::string("none") : "") ;
  for (size_t i = 0; i < below.size(); ++i) md << (i ? ", " : "") << below[i];
  md << "\n";
  write_file_atomic((out / "library.md").string(), md.str());
  write_file_atomic((out / "library.json").string(),
                    json_text(json{{"config", file}, {"episodes_per_object", o.library_episodes}, {"objects", rows}}, 2) + "\n");
  BenchReport report{md.str() + "\nwrote library.md and library.json to " + o.out_dir + "\n", 0, ""};
  if (accepted_total == 0) {
    report.error = "bench --library: no object gave an accepted episode";
    report.status = 1;
  }
  return report;
}

// `label` of the demos against `generate` of CONFIG, each a child on one core: both render the
// same kind of cameras, so frames and images per second compare what each spends around them.
BenchReport bench_label(Context& ctx, const std::string& file, const BenchOptions& o, const Log& log) {
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + o.out_dir + "': " + ec.message());
  std::vector<std::string> extra;
  for (const auto& p : ctx.plugin_paths()) extra.insert(extra.end(), {"--plugin-path", p});
  std::vector<std::string> gen{"generate", file, "--overwrite", "--no-previews", "--workers", "1", "--episodes-per-mode",
                               std::to_string(o.episodes_per_mode), "--out", (out / "generate").string()};
  gen.insert(gen.end(), extra.begin(), extra.end());
  for (const auto& s : ctx.override_texts()) gen.insert(gen.end(), {"--set", s});
  std::vector<std::string> lab{"label", o.label_demos, "--overwrite", "--out", (out / "label").string()};
  if (!o.label_config.empty()) lab.insert(lab.end(), {"--config", o.label_config});
  for (const auto& a : o.label_assets) lab.insert(lab.end(), {"--assets", a});
  lab.insert(lab.end(), extra.begin(), extra.end());
  if (log) log("bench: generate, 1 worker ...");
  const Child g = run_child(ctx.worker_executable, gen, out / "generate", out / "generate.log", o.pin ? 1 : 0);
  if (log) log("bench: label ...");
  const Child l = run_child(ctx.worker_executable, lab, out / "label", out / "label.log", o.pin ? 1 : 0);
  auto rates = [](const Child& c) {
    const double wall = c.stats.at("wall_seconds").get<double>();
    return std::pair<double, double>(c.stats.at("frames").get<double>() / wall, c.stats.at("renders").get<double>() / wall);
  };
  const auto [gf, gi] = rates(g);
  const auto [lf, li] = rates(l);
  json report = {{"config", file}, {"demos", o.label_demos},
                 {"generate", {{"frames", g.stats.at("frames")}, {"renders", g.stats.at("renders")},
                               {"wall_seconds", g.stats.at("wall_seconds")}, {"frames_per_second", gf},
                               {"images_per_second", gi}, {"peak_mb", g.peak_mb}}},
                 {"label", {{"frames", l.stats.at("frames")}, {"renders", l.stats.at("renders")},
                            {"wall_seconds", l.stats.at("wall_seconds")}, {"frames_per_second", lf},
                            {"images_per_second", li}, {"peak_mb", l.peak_mb}}},
                 {"label_over_generate_frames", lf / gf}, {"label_over_generate_images", li / gi}};
  std::ostringstream md;
  md << "# densereward bench --label: " << o.label_demos << " against " << file << " (one core each)\n\n"
     << "| run | frames | images | wall (s) | frames/s | images/s | peak MB |\n|---|---|---|---|---|---|---|\n";
  for (const char* k : {"generate", "label"}) {
    const json& r = report[k];
    md << "| " << k << " | " << r["frames"] << " | " << r["renders"] << " | " << fmt(r["wall_seconds"]) << " | "
       << fmt(r["frames_per_second"], 1) << " | " << fmt(r["images_per_second"], 1) << " | " << fmt(r["peak_mb"], 0) << " |\n";
  }
  md << "\nlabel / generate: " << fmt(lf / gf) << "x the frames per second, " << fmt(li / gi)
     << "x the images per second (generate also renders its grasp views and rejected attempts' frames).\n";
  write_file_atomic((out / "bench_label.md").string(), md.str());
  write_file_atomic((out / "bench_label.json").string(), json_text(report, 2) + "\n");
  return {md.str() + "\nwrote bench_label.md and bench_label.json to " + o.out_dir + "\n", 0, ""};
}

}  // namespace

BenchReport bench(Context& ctx, const std::string& file, const BenchOptions& o, const Log& log) {
  if (o.mpc) {  // rendered as `mpc` renders
    draw_in_lane_threads();
    return bench_mpc(ctx, file, o, log);
  }
  if (o.rl_steps <= 0 && !o.alone_only && ctx.worker_executable.empty())
    throw ConfigError("bench: no densereward executable to run the pipeline with (Context::worker_executable)");
  // One rasteriser thread per renderer, here and in every child run (unless the caller chose):
  // llvmpipe would otherwise spread one worker's rendering over every core, and "per worker" and
  // "alone" would not mean one core.
  ::setenv("LP_NUM_THREADS", "1", 0);
  if (o.rl_steps > 0) return bench_rl(ctx, file, o);
  if (o.library_episodes > 0) return bench_library(ctx, file, o, log);
  if (!o.label_demos.empty()) return bench_label(ctx, file, o, log);
  PipelineConfig cfg = ctx.load(file);
  const fs::path out(o.out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw RunError("cannot create '" + o.out_dir + "': " + ec.message());
  json report;
  report["config"] = file;
  report["source"] = cfg.require("physics").plugin;
  report["cpu_cores"] = std::thread::hardware_concurrency();
  report["lp_num_threads"] = std::getenv("LP_NUM_THREADS");
  const Alone alone = engine_and_renderer_alone(ctx, cfg, o);
  report["engine"] = {{"physics_step_us", 1e6 * alone.step_s}, {"steps_per_second", 1.0 / alone.step_s}};
  report["renderer"] = {{"image_ms", 1e3 * alone.render_s}, {"images_per_second", 1.0 / alone.render_s},
                        {"width", alone.width}, {"height", alone.height}};
  if (log) log("bench: engine " + fmt(1e6 * alone.step_s) + " us/step, renderer " + fmt(1e3 * alone.render_s) + " ms/image");
  if (o.alone_only) {
    write_file_atomic((out / "bench.json").string(), json_text(report, 2) + "\n");
    return {"physics step " + fmt(1e6 * alone.step_s) + " us; render one " + std::to_string(alone.width) + "x" +
                std::to_string(alone.height) + " image " + fmt(1e3 * alone.render_s, 3) +
                " ms (scenes of seeds 1-8)\nwrote bench.json to " + o.out_dir + "\n",
            0, ""};
  }
  std::vector<std::string> common{"generate", file, "--overwrite"};
  if (!o.previews) common.push_back("--no-previews");
  for (const auto& p : ctx.plugin_paths()) common.insert(common.end(), {"--plugin-path", p});
  for (const auto& s : ctx.override_texts()) common.insert(common.end(), {"--set", s});
  report["modes"] = pipeline_per_mode(ctx.worker_executable, cfg, common, o, alone, log);
  report["workers"] = worker_scaling(ctx.worker_executable, common, o, alone, log);
  const std::string md = bench_markdown(file, report, alone, o);
  write_file_atomic((out / "bench.md").string(), md);
  write_file_atomic((out / "bench.json").string(), json_text(report, 2) + "\n");
  return {md + "\nwrote bench.md and bench.json to " + o.out_dir + "\n", 0, ""};
}

}  // namespace densereward
