// `densereward`: the command-line front over the core. Argument parsing only: one function here
// per command (or group of commands) declares its arguments; each command lives in its own file
// behind core/cli/commands.h and calls the workflows (core/workflows/).
#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

#include "core/cli/commands.h"
#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/dataset/swift_export.h"
#include "core/workflows/export.h"
#include "core/service/reward_service.h"
#include "core/workflows/evaluate.h"
#include "core/workflows/generate.h"
#include "core/workflows/bench.h"
#include "core/workflows/explain.h"
#include "core/workflows/mpc.h"
#include "core/workflows/label.h"
#include "core/workflows/shape.h"
#include "core/workflows/train.h"
#include "densereward/plugin_abi.h"

#ifndef DENSEREWARD_VERSION
#define DENSEREWARD_VERSION "0.0.0"
#endif

namespace {

constexpr int kExitRunError = 1;
constexpr int kExitUsage = 2;

using densereward::Context;
namespace cli = densereward::cli;

// What every command's callback shares: the global options, and the exit code its command returns.
struct Front {
  std::vector<std::string> plugin_paths;  // --plugin-path, highest priority first
  std::vector<std::string> overrides;     // --set KEY=VALUE
  int code = 0;

  // Runs a command with the Context of the parsed options: worker processes are this executable,
  // Ctrl-C stops long workflows through the interrupt flag.
  template <class Command>
  void run(Command&& command) {
    Context ctx(plugin_paths, overrides);
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) ctx.worker_executable = self.string();
    ctx.stop = cli::InterruptScope::flag();
    code = command(ctx);
  }
};

void add_skip_damaged_flag(CLI::App& app, bool& flag) {
  app.add_flag("--skip-damaged", flag,
               "leave out damaged episodes (unreadable, labels outside [0, 1], checksum mismatch), listing them, "
               "instead of refusing the dataset");
}

void add_override_option(CLI::App& app, Front& f) {
  app.add_option("--set", f.overrides, "override a config key, e.g. --set modes.0.weight=2 (repeatable)")
      ->type_name("KEY=VALUE");
}

// CLI11 answers an unknown subcommand with "A subcommand is required"; name it instead.
// Returns an error text, or empty when every command word is known.
std::string unknown_command(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  std::string chain = "densereward";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (arg.rfind("-", 0) == 0) {
      // An option of this command or of one above it (they fall through) that takes a value.
      bool takes_value = false;
      if (arg.find('=') == std::string::npos)
        for (CLI::App* a = current; a != nullptr && !takes_value; a = a->get_parent())
          if (const CLI::Option* opt = a->get_option_no_throw(arg)) takes_value = opt->get_type_size_min() > 0;
      if (takes_value && i + 1 < argc) ++i;  // skip its value
      continue;
    }
    const auto subs = current->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) break;  // a leaf: the rest are its positionals
    CLI::App* next = nullptr;
    std::string names;
    for (CLI::App* s : subs) {
      names += (names.empty() ? "" : ", ") + s->get_name();
      if (s->get_name() == arg) next = s;
    }
    if (next == nullptr)
      return "unknown command '" + arg + "' for '" + chain + "'; expected one of: " + names;
    current = next;
    chain += " " + arg;
  }
  return "";
}

// A file the project ships (densereward::shipped_file), or its path in the source tree's layout
// when neither the installed share/ nor the source tree has it (the error then names that path).
std::string shipped_file(const std::string& path) {
  const std::string found = densereward::shipped_file(path);
  return found.empty() ? path : found;
}

// The shipped system prompt, and the LeRobot exporter (a Python tool).
std::string default_prompt_file() { return shipped_file("configs/prompts/reward_prompt.txt"); }
std::string default_lerobot_tool() { return shipped_file("tools/lerobot_export.py"); }

void add_plugins_commands(CLI::App& app, Front& f) {
  CLI::App* plugins = app.add_subcommand("plugins", "list and describe the available plugins");
  plugins->require_subcommand(1);
  plugins->add_subcommand("list", "list every plugin found on the search path")
      ->callback([&f] { f.run([](Context& c) { return cli::plugins_list(c); }); });
  auto name = std::make_shared<std::string>();
  CLI::App* describe = plugins->add_subcommand("describe", "print a plugin's parameters, defaults and docs");
  describe->add_option("NAME", *name, "plugin name")->required();
  describe->callback([&f, name] { f.run([&](Context& c) { return cli::plugins_describe(c, *name); }); });
}

void add_config_commands(CLI::App& app, Front& f) {
  CLI::App* config = app.add_subcommand("config", "check and show pipeline configs");
  config->require_subcommand(1);
  auto file = std::make_shared<std::string>();
  CLI::App* check =
      config->add_subcommand("check", "validate a config: keys, types, ranges, plugins (errors name file:line)");
  check->add_option("FILE", *file, "pipeline YAML")->required();
  add_override_option(*check, f);
  check->callback([&f, file] { f.run([&](Context& c) { return cli::config_check(c, *file); }); });
  CLI::App* show = config->add_subcommand("show", "print the effective config with every default filled in");
  show->add_option("FILE", *file, "pipeline YAML")->required();
  add_override_option(*show, f);
  show->callback([&f, file] { f.run([&](Context& c) { return cli::config_show(c, *file); }); });
}

void add_scene_commands(CLI::App& app, Front& f) {
  struct Args {
    std::string file, out_dir = "out/scene";
    std::uint64_t seed = 1;
  };
  auto a = std::make_shared<Args>();
  CLI::App* scene = app.add_subcommand("scene", "sample and look at scenes");
  scene->require_subcommand(1);
  CLI::App* render =
      scene->add_subcommand("render", "sample the scene of a seed and write each camera's RGB and depth PNG");
  render->add_option("CONFIG", a->file, "pipeline YAML")->required();
  render->add_option("--seed", a->seed, "episode seed")->capture_default_str();
  render->add_option("--out", a->out_dir, "output directory")->capture_default_str();
  add_override_option(*render, f);
  render->callback([&f, a] { f.run([&](Context& c) { return cli::scene_render(c, a->file, a->seed, a->out_dir); }); });
}

void add_label_command(CLI::App& app, Front& f) {
  auto r = std::make_shared<densereward::LabelRequest>();
  CLI::App* label = app.add_subcommand(
      "label", "label demonstrations recorded by others (robosuite/robomimic HDF5: LIBERO, MimicGen, ...) into a dataset");
  label->add_option("DEMOS", r->demos, "the demonstration file (data/demo_N with states, actions, model_file)")->required();
  label->add_option("--out", r->out, "dataset directory")->required();
  label->add_option("--config", r->config, "cameras, renderer and episode thresholds (default: configs/label_robosuite.yaml)");
  label->add_option("--assets", r->assets,
                    "robosuite's models/assets folder, where a recorded asset path is not found (repeatable; "
                    "scripts/fetch_robosuite_assets.sh prints one)");
  label->add_option("--object", r->object, "the object's body (default: robosuite's for the file's env)");
  label->add_option("--container", r->container, "the container's body ('none': the task has none)");
  label->add_option("--table", r->table, "the table's body")->capture_default_str();
  label->add_option("--robot-root", r->robot_root, "the robot's root body");
  label->add_option("--ee-link", r->ee_link, "the tool centre body");
  label->add_flag("--no-images", r->no_images, "no camera frames (labels, states and events only)");
  label->add_flag("--overwrite", r->overwrite, "replace a dataset already in --out");
  label->add_option("--branch", r->branch_modes,
                    "failure modes (the config's modes: names) to branch every demo into, from one of its frames "
                    "before the hand touches anything: fall, miss, smooth, collision, ...")
      ->delimiter(',');
  label->add_option("--branch-frame", r->branch_frame, "the frame to branch at (default: half-way to the first touch)");
  label->add_option("--branch-tries", r->branch_tries, "seeds tried per demo and mode")->capture_default_str();
  add_override_option(*label, f);
  label->callback([&f, r] { f.run([&](Context& c) { return cli::label(c, *r); }); });
}

void add_generate_command(CLI::App& app, Front& f) {
  struct Args {
    densereward::GenerateRequest request;
    bool no_previews = false;
  };
  auto a = std::make_shared<Args>();
  densereward::GenerateOptions& gen = a->request.options;
  CLI::App* generate = app.add_subcommand("generate", "generate labelled episodes into a dataset directory");
  generate->add_option("CONFIG", a->request.config, "pipeline YAML")->required();
  generate->add_option("--episodes", gen.episodes, "accepted episodes to write")->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  generate->add_option("--episodes-per-mode", gen.episodes_per_mode,
                       "accepted episodes of every mode (overrides --episodes and the weights)")
      ->check(CLI::Range(1, 100000000));
  generate->add_option("--out", gen.out_dir, "output directory")->capture_default_str();
  generate->add_option("--seed", gen.seed, "run seed (slot s tries seeds hashed from (seed, s, 0), (seed, s, 1), ...; runs of different seeds share no scene)")
      ->capture_default_str();
  generate->add_option("--episodes-per-shard", gen.episodes_per_shard, "episodes per HDF5 file")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  generate->add_option("--max-attempts", gen.max_attempts,
                       "attempts per episode (seeds tried) after which its mode is stopped")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  generate->add_flag("--no-previews", a->no_previews, "skip the MP4 and PNG previews");
  generate->add_option("--workers", gen.workers, "episodes run at once (threads, each with its own plugins)")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  generate->add_option("--shard", a->request.shard,
                       "make shard K of N (K/N), or take K and N from the launcher: 'mpi' (mpirun) or 'slurm' "
                       "(a job array); the shard is written to OUT/shard-K-of-N")
      ->type_name("K/N|mpi|slurm");
  generate->add_option("--resume", a->request.resume, "continue the run in DIR (killed or interrupted) where it stopped")
      ->type_name("DIR");
  generate->add_flag("--overwrite", gen.overwrite, "replace a run or dataset already in the output directory");
  generate->add_option("--modes", gen.modes, "only these of the config's modes (comma-separated)")
      ->delimiter(',')->type_name("MODE,...");
  generate->add_option("--isolation", gen.isolation,
                       "where plugins run: 'process' (a child process per worker: a crash, hang or memory blow-up "
                       "costs one attempt; the default with more than one worker) or 'thread'")
      ->check(CLI::IsMember({"thread", "process"}))->type_name("thread|process");
  generate->add_option("--attempt-timeout", gen.limits.attempt_timeout_s,
                       "seconds one attempt may take in a worker process before it is killed")
      ->capture_default_str()->check(CLI::Range(1.0, 1e6));
  generate->add_option("--worker-memory", gen.limits.memory_mb, "resident memory (MB) a worker process may use")
      ->capture_default_str()->check(CLI::Range(64.0, 1e7));
  generate->add_option("--max-crashes", gen.max_crashes,
                       "attempts in a row a plugin may lose to worker faults before it is stopped")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  add_override_option(*generate, f);
  generate->callback([&f, a] {
    a->request.options.previews = !a->no_previews;
    f.run([&](Context& c) { return cli::generate(c, a->request); });
  });
  // The worker process of `generate --isolation process`; started by generate, not by people.
  auto worker_config = std::make_shared<std::string>();
  CLI::App* worker = app.add_subcommand("worker", "");
  worker->group("");
  worker->add_option("CONFIG", *worker_config, "pipeline YAML")->required();
  add_override_option(*worker, f);
  worker->callback([&f, worker_config] { f.run([&](Context& c) { return cli::worker(c, *worker_config); }); });
}

void add_bench_command(CLI::App& app, Front& f) {
  struct Args {
    std::string file;
    densereward::BenchOptions options;
    bool no_pin = false;
  };
  auto a = std::make_shared<Args>();
  densereward::BenchOptions& o = a->options;
  CLI::App* bench = app.add_subcommand(
      "bench", "measure engine, renderer, the pipeline per mode and generate with 1..N workers, side by side");
  bench->add_option("CONFIG", a->file, "pipeline YAML")->required();
  bench->add_option("--episodes-per-mode", o.episodes_per_mode, "accepted episodes per mode and run")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  bench->add_option("--workers", o.workers, "worker counts to compare (comma-separated)")
      ->delimiter(',')->capture_default_str()->check(CLI::Range(1, 1024));
  bench->add_option("--steps", o.steps, "physics steps timed alone")->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  bench->add_option("--renders", o.renders, "images rendered alone")->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  bench->add_flag("--previews", o.previews, "write MP4 and PNG previews in the pipeline runs");
  bench->add_flag("--no-pin", a->no_pin, "let N-worker runs use every core instead of N of them");
  bench->add_flag("--mpc", o.mpc,
                  "time MPC decision steps (CONFIG: e.g. configs/mpc.yaml) for the inputs scorers ask for, on "
                  "--workers lanes, instead of generation");
  bench->add_option("--mpc-steps", o.mpc_steps, "MPC decision steps timed per input and lane count")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  bench->add_option("--rl", o.rl_steps,
                    "time N steps of the RL environment (CONFIG: e.g. configs/rl.yaml, as configured with --set) "
                    "instead of generation")
      ->check(CLI::Range(1, 100000000));
  bench->add_flag("--alone", o.alone_only,
                  "time the physics engine and the renderer alone (render: scenes of seeds 1-8), without the "
                  "pipeline runs: e.g. configs/randomized.yaml against configs/default.yaml");
  bench->add_option("--library", o.library_episodes,
                    "the library sweep: N success episodes of every object of the library (one generate each, "
                    "--workers' largest count), acceptance per object in library.md")
      ->check(CLI::Range(1, 100000));
  bench->add_option("--label", o.label_demos,
                    "time `label` of this demonstration file against `generate` of CONFIG, one core each "
                    "(bench_label.md)");
  bench->add_option("--label-config", o.label_config, "the label run's --config (default: configs/label_robosuite.yaml)");
  bench->add_option("--label-assets", o.label_assets, "the label run's --assets (repeatable)");
  bench->add_option("--out", o.out_dir, "output directory (bench.md, bench.json)")->capture_default_str();
  add_override_option(*bench, f);
  bench->callback([&f, a] {
    a->options.pin = !a->no_pin;
    f.run([&](Context& c) { return cli::bench(c, a->file, a->options); });
  });
}

void add_dataset_commands(CLI::App& app, Front& f) {
  struct Args {
    std::vector<std::string> inputs;
    std::string out, dir;
    bool overwrite = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* merge = app.add_subcommand("merge", "join the shards of a sharded run into one dataset");
  merge->add_option("SHARDS", a->inputs, "shard directories, or a directory holding shard-K-of-N ones")->required();
  merge->add_option("--out", a->out, "output dataset directory")->required();
  merge->add_flag("--overwrite", a->overwrite, "replace a dataset already in --out");
  merge->callback([&f, a] { f.run([&](Context& c) { return cli::merge(c, a->inputs, a->out, a->overwrite); }); });
  CLI::App* compare = app.add_subcommand(
      "compare", "runs of one config on several sources side by side: outcomes per mode, one column per source");
  compare->add_option("RUNS", a->inputs, "run directories (each with its stats.json)")->required();
  compare->add_option("--out", a->out, "also write the tables to this Markdown file");
  compare->callback([&f, a] { f.run([&](Context& c) { return cli::compare(c, a->inputs, a->out); }); });
  CLI::App* verify =
      app.add_subcommand("verify", "check every episode against its checksum; name corrupt and missing ones");
  verify->add_option("DIR", a->dir, "dataset directory")->required();
  verify->callback([&f, a] { f.run([&](Context& c) { return cli::verify(c, a->dir); }); });
  CLI::App* inspect = app.add_subcommand("inspect", "print a dataset's statistics and shards");
  inspect->add_option("DIR", a->dir, "dataset directory")->required();
  inspect->callback([&f, a] { f.run([&](Context& c) { return cli::inspect(c, a->dir); }); });
}

void add_eval_command(CLI::App& app, Front& f) {
  auto r = std::make_shared<densereward::EvaluateRequest>();
  CLI::App* eval = app.add_subcommand("eval", "score a dataset with a scorer: MAE per source and mode, VOC, plots");
  eval->add_option("DATASET", r->dataset, "dataset directory")->required();
  eval->add_option("--scorer", r->scorers,
                   "scorer plugin (repeatable: one table of them all; keys: --set scorer.KEY=VALUE go to the scorers "
                   "that have them)")->required();
  eval->add_option("--camera", r->options.camera, "camera the scorer sees")->capture_default_str();
  eval->add_option("--split", r->options.split, "all, train or test (split.json, fixed by --split-seed)")
      ->capture_default_str();
  eval->add_option("--split-seed", r->options.split_seed, "seed of the train/test split")->capture_default_str();
  eval->add_option("--out", r->out_dir,
                   "output directory (default DATASET/eval_SCORER; with several scorers, OUT/SCORER each)");
  eval->add_option("--plots-per-mode", r->plots_per_mode, "episodes plotted per mode")->capture_default_str();
  add_skip_damaged_flag(*eval, r->skip_damaged);
  add_override_option(*eval, f);
  eval->callback([&f, r] { f.run([&](Context& c) { return cli::eval(c, *r); }); });
}

void add_shape_command(CLI::App& app, Front& f) {
  struct Args {
    std::string dataset, scorer;
    densereward::ShapeOptions options;
  };
  auto a = std::make_shared<Args>();
  densereward::ShapeOptions& o = a->options;
  CLI::App* shape = app.add_subcommand("shape", "RL reward shaping over a dataset with a scorer (PPO- or DSRL-style)");
  shape->add_option("DATASET", a->dataset, "dataset directory")->required();
  shape->add_option("--scorer", a->scorer, "scorer plugin")->required();
  shape->add_option("--rule", o.rule, "ppo: alpha r_sim + beta r_model per chunk; dsrl: -1 + r_model")
      ->capture_default_str();
  shape->add_option("--chunk", o.chunk, "action chunk C (ppo)")->capture_default_str()->check(CLI::Range(1, 10000));
  shape->add_option("--max-steps", o.max_steps, "T_max (ppo: beta = C / T_max)")->capture_default_str()
      ->check(CLI::Range(1, 100000000));
  shape->add_option("--camera", o.camera, "camera the scorer sees")->capture_default_str();
  shape->add_option("--out", o.out, "CSV of episode, step, r_sim, r_model, r_shaped")->required();
  add_skip_damaged_flag(*shape, o.skip_damaged);
  add_override_option(*shape, f);
  shape->callback([&f, a] { f.run([&](Context& c) { return cli::shape(c, a->dataset, a->scorer, a->options); }); });
}

void add_serve_command(CLI::App& app, Front& f) {
  struct Args {
    std::string scorer, token_file;
    bool allow_unauthenticated = false;
    densereward::ServiceOptions service;
  };
  auto a = std::make_shared<Args>();
  densereward::ServiceOptions& service = a->service;
  CLI::App* serve =
      app.add_subcommand("serve", "serve a scorer over HTTP (JSON; binds 127.0.0.1 unless told otherwise)");
  serve->add_option("--scorer", a->scorer, "scorer plugin")->required();
  serve->add_option("--port", service.port, "TCP port (0: any free port, printed)")->capture_default_str()
      ->check(CLI::Range(0, 65535));
  serve->add_option("--host", service.host, "address to bind")->capture_default_str();
  serve->add_option("--max-batch", service.max_batch, "most items per /score_batch")->capture_default_str();
  serve->add_option("--max-image-side", service.max_image_side, "largest image side accepted (px, at most 65535)")
      ->capture_default_str();
  serve->add_option("--max-body-bytes", service.max_body_bytes, "largest request body accepted (bytes; more get 413)")
      ->capture_default_str()->check(CLI::Range(size_t{1024}, size_t{1} << 34));
  serve->add_option("--max-in-flight", service.threads, "score requests served at once (more get 429)")
      ->capture_default_str()->check(CLI::Range(1, 1024));
  serve->add_option("--max-json-depth", service.max_json_depth, "deepest nesting of arrays and objects in a body (more: 400)")
      ->capture_default_str();
  serve->add_option("--max-request-pixels", service.max_request_pixels,
                    "decoded pixels one request's images may hold, counted from their headers (more: 413)")
      ->capture_default_str();
  serve->add_option("--max-pixels-in-flight", service.max_pixels_in_flight,
                    "decoded pixels all requests together may hold (more: 429)")
      ->capture_default_str();
  serve->add_option("--max-connections", service.max_connections, "connections served at once, one thread each")
      ->capture_default_str();
  serve->add_option("--max-waiting", service.max_waiting,
                    "connections sending a request or idle at once; beyond, the longest waiting is cut (408)")
      ->capture_default_str();
  serve->add_option("--request-timeout", service.request_timeout_s, "seconds a connection has to send one whole request (then 408)")
      ->capture_default_str();
  serve->add_option("--token-file", a->token_file,
                    "require 'Authorization: Bearer TOKEN' on every request, TOKEN read from this file "
                    "(or from $DENSEREWARD_SERVICE_TOKEN; never from the command line)")
      ->type_name("FILE");
  serve->add_flag("--allow-unauthenticated", a->allow_unauthenticated,
                  "serve a --host other than loopback without a token (anyone who reaches the port may use it)");
  add_override_option(*serve, f);
  serve->callback([&f, a] {
    f.run([&](Context& c) { return cli::serve(c, a->scorer, a->service, a->token_file, a->allow_unauthenticated); });
  });
}

void add_mpc_command(CLI::App& app, Front& f) {
  struct Args {
    densereward::MpcRequest request;
    std::string scorer_a, scorer_b;
    bool no_videos = false;
  };
  auto a = std::make_shared<Args>();
  densereward::MpcRequest& r = a->request;
  CLI::App* mpc = app.add_subcommand("mpc", "model-predictive control with scorers: the paper's Table 2 (d_min)");
  mpc->add_option("CONFIG", r.config, "pipeline YAML with an mpc: section")->required();
  mpc->add_option("--scorer", r.scorers, "scorer plugin, or a built-in: ideal, oracle_label, oracle_distance (repeatable: one row each)");
  mpc->add_option("--scorer-a", a->scorer_a, "first scorer of a comparison on identical seeds");
  mpc->add_option("--scorer-b", a->scorer_b, "second scorer of the comparison");
  mpc->add_option("--out", r.out_dir, "output directory")->capture_default_str();
  mpc->add_flag("--no-videos", a->no_videos, "skip the MP4 of each episode");
  mpc->add_option("--record-groups", r.groups_file,
                  "write every decision's candidates (frames as mpc.record_* says, labels) to this HDF5 file, for "
                  "`train --groups`")->type_name("FILE");
  add_override_option(*mpc, f);
  mpc->callback([&f, a] {
    if (!a->scorer_a.empty()) a->request.scorers.push_back(a->scorer_a);
    if (!a->scorer_b.empty()) a->request.scorers.push_back(a->scorer_b);
    a->request.videos = !a->no_videos;
    f.run([&](Context& c) { return cli::mpc(c, a->request); });
  });
}

void add_explain_command(CLI::App& app, Front& f) {
  auto o = std::make_shared<densereward::ExplainOptions>();
  CLI::App* explain = app.add_subcommand(
      "explain", "what MPC's recorded candidates show: rank correlations per step; a scorer's occlusion maps");
  explain->add_option("GROUPS", o->groups_file, "candidate-group file (`mpc --record-groups`)")->required();
  explain->add_option("--group", o->groups,
                      "group index (groups.csv lists them): score its candidates again with --scorer and draw maps "
                      "(repeatable)");
  explain->add_option("--scorer", o->scorer, "scorer plugin to explain (keys: --set scorer.KEY=VALUE)");
  explain->add_option("--patch", o->occlusion.patch, "side of the hidden square (px of the recorded frames)")
      ->capture_default_str();
  explain->add_option("--stride", o->occlusion.stride, "step between hidden squares (px)")->capture_default_str();
  explain->add_option("--scale", o->scale, "the picture draws frames this many times their size")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  explain->add_option("--out", o->out, "output directory")->capture_default_str();
  add_override_option(*explain, f);
  explain->callback([&f, o] { f.run([&](Context& c) { return cli::explain(c, *o); }); });
}

void add_export_commands(CLI::App& app, Front& f) {
  struct Args {
    std::string dataset, out, model, trainer = "learned_trainer";
    densereward::SwiftOptions swift;
    densereward::LerobotOptions lerobot;
  };
  auto a = std::make_shared<Args>();
  densereward::SwiftOptions& swift = a->swift;
  swift.prompt_file = default_prompt_file();
  CLI::App* exporter = app.add_subcommand("export", "export a dataset for training stacks");
  exporter->require_subcommand(1);
  CLI::App* to_swift = exporter->add_subcommand("swift", "ms-swift JSONL for VLM fine-tuning, one sample per frame");
  to_swift->add_option("DATASET", a->dataset, "dataset directory")->required();
  to_swift->add_option("--out", a->out, "JSONL file (images go to <name>_images/ beside it)")->required();
  to_swift->add_option("--history", swift.history, "history frames before the current one (0..3)")
      ->capture_default_str()->check(CLI::Range(0, 3));
  to_swift->add_option("--history-stride", swift.stride, "seconds between history frames")->capture_default_str()
      ->check(CLI::Range(0.001, 60.0));
  to_swift->add_option("--every", swift.every, "one sample every N frames")->capture_default_str()
      ->check(CLI::Range(1, 100000));
  to_swift->add_option("--camera", swift.camera, "camera of the images")->capture_default_str();
  to_swift->add_option("--prompt", swift.prompt_file, "system prompt file")->capture_default_str();
  to_swift->add_option("--split", swift.split.side, "all, train or test: a side of the dataset's seeded split (split.json)")
      ->capture_default_str();
  to_swift->add_option("--split-seed", swift.split.seed, "seed of the train/test split (when split.json is first drawn)")
      ->capture_default_str();
  add_skip_damaged_flag(*to_swift, swift.skip_damaged);
  to_swift->callback([&f, a] { f.run([&](Context& c) { return cli::export_swift_command(c, a->dataset, a->swift, a->out); }); });
  densereward::LerobotOptions& lr = a->lerobot;
  lr.tool = default_lerobot_tool();
  if (const char* py = std::getenv("DENSEREWARD_PYTHON"); py && *py) lr.python = py;
  CLI::App* to_lerobot = exporter->add_subcommand("lerobot", "a LeRobot v3.0 dataset (parquet, H.264 videos, stats)");
  to_lerobot->add_option("DATASET", a->dataset, "dataset directory")->required();
  to_lerobot->add_option("--out", a->out, "the LeRobot dataset directory")->required();
  to_lerobot->add_option("--split", lr.split.side, "all, train or test: a side of the dataset's seeded split")
      ->capture_default_str();
  to_lerobot->add_option("--split-seed", lr.split.seed, "seed of the train/test split (when split.json is first drawn)")
      ->capture_default_str();
  to_lerobot->add_option("--crf", lr.crf, "H.264 quality, lower is closer to the frames")->capture_default_str()
      ->check(CLI::Range(0, 51));
  to_lerobot->add_option("--python", lr.python, "Python with pyarrow, av and h5py (default: $DENSEREWARD_PYTHON or python3)")
      ->capture_default_str();
  to_lerobot->add_option("--tool", lr.tool, "the exporter script")->capture_default_str();
  to_lerobot->add_flag("--overwrite", lr.overwrite, "replace a non-empty --out");
  add_skip_damaged_flag(*to_lerobot, lr.skip_damaged);
  to_lerobot->callback([&f, a] { f.run([&](Context& c) { return cli::export_lerobot_command(c, a->dataset, a->lerobot, a->out); }); });
  CLI::App* to_onnx =
      exporter->add_subcommand("onnx", "a trained reward model as ONNX, for the `onnx` scorer and other runtimes");
  to_onnx->add_option("MODEL", a->model, "model file written by `densereward train`")->required();
  to_onnx->add_option("--out", a->out, "the .onnx file")->required();
  to_onnx->add_option("--trainer", a->trainer, "trainer plugin that wrote the model")->capture_default_str();
  to_onnx->callback([&f, a] { f.run([&](Context& c) { return cli::export_model(c, a->model, "onnx", a->trainer, a->out); }); });
}

void add_train_command(CLI::App& app, Front& f) {
  auto r = std::make_shared<densereward::TrainRequest>();
  densereward::TrainingSelection& sel = r->selection;
  CLI::App* train = app.add_subcommand("train", "train a reward model on a dataset (CPU), with checkpoints and resume");
  train->add_option("DATASET", r->dataset, "dataset directory")->required();
  train->add_option("--out", r->out, "model file to write (OUT.json gets the training record)")->required();
  train->add_option("--history", r->history, "history frames before the current one (trainer.history)")
      ->check(CLI::Range(0, 16));
  train->add_option("--epochs", r->epochs, "epochs (trainer.epochs)")->check(CLI::Range(1, 100000));
  train->add_option("--modes", sel.modes, "train only on these failure modes (comma-separated)")
      ->delimiter(',')->type_name("MODE,...");
  train->add_option("--trainer", r->trainer, "trainer plugin (its keys: --set trainer.KEY=VALUE)")
      ->capture_default_str();
  train->add_option("--camera", sel.camera, "camera the model sees")->capture_default_str();
  train->add_option("--split", sel.split,
                    "train: the train side of split.json (what `eval --split test` leaves out); all: every episode")
      ->capture_default_str()->check(CLI::IsMember({"train", "all"}));
  train->add_option("--split-seed", sel.split_seed, "seed of the train/test split")->capture_default_str();
  train->add_option("--validation", sel.validation_fraction, "share of each mode's episodes held out for validation")
      ->capture_default_str()->check(CLI::Range(0.0, 0.9));
  train->add_option("--groups", sel.groups,
                    "candidate groups (`mpc --record-groups` files) to train on besides, for a ranking loss (repeatable)")
      ->type_name("FILE");
  train->add_option("--checkpoints", r->checkpoints, "checkpoint directory (default OUT.checkpoints)");
  train->add_flag("--resume", r->resume, "continue from the last checkpoint");
  add_override_option(*train, f);
  train->callback([&f, r] { f.run([&](Context& c) { return cli::train(c, *r); }); });
}

void add_ablate_command(CLI::App& app, Front& f) {
  auto file = std::make_shared<std::string>();
  CLI::App* ablate = app.add_subcommand(
      "ablate", "the learned scorer's ablations: failure data, history frames, cross-source (generates what is missing)");
  ablate->add_option("CONFIG", *file, "YAML with an ablate: section and a trainer: block")->required();
  add_override_option(*ablate, f);
  ablate->callback([&f, file] { f.run([&](Context& c) { return cli::ablate(c, *file); }); });
}

void add_report_command(CLI::App& app, Front& f) {
  struct Args {
    std::string dir, out = "report";
    std::vector<std::string> evals;
    int page_size = 50;
    bool skip_damaged = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* report = app.add_subcommand(
      "report", "write a static HTML report of a dataset (and its evaluations) that opens from file://");
  report->add_option("DIR", a->dir, "dataset directory")->required();
  report->add_option("--eval", a->evals, "an `eval` output directory on this dataset (repeatable: one per scorer)")
      ->type_name("EVAL_DIR");
  report->add_option("--out", a->out, "report directory (index.html inside)")->capture_default_str();
  report->add_option("--page-size", a->page_size, "gallery episodes per page")->capture_default_str()
      ->check(CLI::Range(1, 10000));
  add_skip_damaged_flag(*report, a->skip_damaged);
  report->callback([&f, a] {
    f.run([&](Context& c) { return cli::report(c, a->dir, a->evals, a->out, a->page_size, a->skip_damaged); });
  });
}

}  // namespace

int main(int argc, char** argv) {
  using namespace densereward;
  Front f;
  CLI::App app{
      "DenseReward: failure-aware dense reward data for robot manipulation, and the tools to "
      "measure and use reward models"};
  app.set_version_flag("--version",
                       std::string("densereward ") + DENSEREWARD_VERSION + " (plugin ABI " +
                           std::to_string(DENSEREWARD_ABI_MAJOR) + "." + std::to_string(DENSEREWARD_ABI_MINOR) +
                           ", toolchain " + DENSEREWARD_TOOLCHAIN_TAG + ")");
  app.require_subcommand(1);
  app.fallthrough();
  app.add_option("--plugin-path", f.plugin_paths,
                 "directory to search for plugin libraries (repeatable; searched before "
                 "DENSEREWARD_PLUGIN_PATH and the install directory)")
      ->type_name("DIR");
  add_plugins_commands(app, f);
  add_config_commands(app, f);
  add_scene_commands(app, f);
  add_generate_command(app, f);
  add_label_command(app, f);
  add_bench_command(app, f);
  add_dataset_commands(app, f);
  add_eval_command(app, f);
  add_shape_command(app, f);
  add_serve_command(app, f);
  add_mpc_command(app, f);
  add_explain_command(app, f);
  add_export_commands(app, f);
  add_train_command(app, f);
  add_ablate_command(app, f);
  add_report_command(app, f);

  if (const std::string err = unknown_command(app, argc, argv); !err.empty()) {
    std::cerr << "error: " << err << "\nRun with --help for more information.\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and the usage hint
    return kExitUsage;
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const RunError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRunError;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitRunError;
  }
  return f.code;
}
