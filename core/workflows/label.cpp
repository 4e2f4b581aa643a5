#include "core/workflows/label.h"

#include <filesystem>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/common/stopwatch.h"
#include "core/config/pipeline_config.h"
#include "core/dataset/hdf5_shards.h"
#include "core/dataset/hdf5_writer.h"
#include "core/common/seed_hash.h"
#include "core/demos/demo_branch.h"
#include "core/demos/demo_labeller.h"
#include "core/episode/episode_runner.h"
#include "core/pipeline/generation_stats.h"
#include "core/pipeline/plugin_set.h"
#include "core/scene/world_factory.h"

namespace fs = std::filesystem;

namespace densereward {
namespace {

// The plugins branches run with: the config's physics, renderer, planner and modes, and which of
// those modes each requested one is. ConfigError naming the config and a mode it lacks.
struct BranchPlugins {
  std::unique_ptr<PluginSet> set;
  std::vector<int> modes;  // index into set->modes, per requested mode
};
BranchPlugins branch_plugins(Context& ctx, const PipelineConfig& config, const LabelRequest& r) {
  BranchPlugins b;
  if (r.branch_modes.empty()) return b;
  if (r.branch_tries < 1) throw ConfigError("label: --branch-tries must be at least 1, not " + std::to_string(r.branch_tries));
  b.set = make_plugin_set(config, ctx.registry(), false);
  std::string names;
  for (const PluginSet::Mode& m : b.set->modes) names += (names.empty() ? "" : ", ") + m.name;
  for (const std::string& want : r.branch_modes) {
    int found = -1;
    for (size_t i = 0; i < b.set->modes.size(); ++i)
      if (b.set->modes[i].name == want) found = static_cast<int>(i);
    if (found < 0)
      throw ConfigError("label: --branch " + want + ": " + config.source() + " has no such mode in modes: (it has " +
                        (names.empty() ? std::string("none") : names) + ")");
    b.modes.push_back(found);
  }
  return b;
}

}  // namespace

LabelSummary label_demonstrations(Context& ctx, const LabelRequest& r, const Log& log) {
  const auto t0 = SteadyClock::now();
  const RobosuiteDemoFile file(r.demos);
  std::error_code ec;
  const std::string shard = (fs::path(r.out) / "data_000.hdf5").string();
  if (fs::exists(shard, ec) && !r.overwrite)
    throw ConfigError("'" + r.out + "' already holds a dataset; choose another --out or replace it with --overwrite");
  std::string config_path = r.config.empty() ? shipped_file("configs/label_robosuite.yaml") : r.config;
  if (config_path.empty()) throw ConfigError("label: no --config given and the shipped configs/label_robosuite.yaml is not found");
  const PipelineConfig config = ctx.load(config_path);

  // What the demos are of: robosuite's names for the file's env, each one replaceable.
  DemoScene names;
  try {
    names = robosuite_scene(file.env());
  } catch (const ConfigError&) {
    if (r.object.empty()) throw;
  }
  if (!r.object.empty()) names.object = r.object;
  if (!r.container.empty()) names.container = r.container == "none" ? "" : r.container;
  if (!r.table.empty()) names.table = r.table;
  if (!r.robot_root.empty()) names.robot_root = r.robot_root;
  if (!r.ee_link.empty()) names.ee_link = r.ee_link;
  if (names.instruction.empty()) names.instruction = "pick up the " + names.object;

  DemoLabelOptions o;
  o.scene = names;
  o.asset_dirs = r.assets;
  o.source = "robosuite";
  o.actions_info = file.env_info();
  o.episode = episode_options(config.require("episode").extras);
  PluginPtr<Renderer> renderer;
  const WorldConfig world = config.world();
  if (!r.no_images) {
    const ConfigBlock& rb = config.require("renderer");
    renderer = ctx.registry().create<Renderer>(*rb.factory, rb.params);
    o.renderer = renderer.get();
    o.cameras = [&world](const RobotSpec& robot) { return camera_specs(world, robot); };
  }
  // The frame rate the demos were recorded at (robosuite's control_freq), from the first that
  // reads (a demo that does not is reported below with the others).
  double frame_hz = 20.0;
  for (const std::string& name : file.demos()) {
    try {
      const RobosuiteDemo d = file.read(name);
      if (d.states.rows() > 1 && d.states(1, 0) > d.states(0, 0)) frame_hz = 1.0 / (d.states(1, 0) - d.states(0, 0));
      break;
    } catch (const ConfigError&) {
    }
  }
  BranchPlugins branching = branch_plugins(ctx, config, r);
  fs::create_directories(r.out);
  const std::string pending = (fs::path(r.out) / ".label_pending.hdf5").string();
  const std::string digest = config.digest();
  LabelSummary summary;
  Json report = Json::array();
  std::ostringstream md, branch_md;
  branch_md << "\n## Branches\n\nEach labelled demo branched at one frame into simulated failures of its scene (" +
                   std::to_string(r.branch_tries) + " seeds at most per mode; the first accepted is kept).\n\n"
               "| demo | mode | branch frame | attempts | accepted | dataset episode | rejections |\n"
               "|---|---|---|---|---|---|---|\n";
  int written = 0;
  // stats.json and stats.md as generate writes them (the report, `compare` and bench --label read
  // them): the demos one row (their episodes' failure_mode is success), each branch mode its own.
  static constexpr const char* kDemos = "demos (success)";
  GenerationStats stats;
  stats.source = "robosuite";
  long demo_images = 0;
  auto reject = [&stats](ModeStats& m, const std::string& reason, const std::string& detail) {
    ++m.rejections[reason];
    ++stats.rejections[reason];
    if (!detail.empty()) stats.rejection_details[reason] = detail;
  };
  md << "# Labelled demonstrations\n\n`" << r.demos << "` (robosuite env " << file.env() << "), " << file.demos().size()
     << " demos.\n\n| demo | frames | contact | lift_off | release | outcome | success | model changes | why not labelled |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  {
    Hdf5ShardWriter writer(pending, env_args_json(digest, "robosuite", frame_hz));
    for (const std::string& name : file.demos()) {
      Json entry = {{"demo", name}};
      try {
        const RobosuiteDemo demo = file.read(name);
        const LabelledDemo labelled = label_demo(demo, r.demos, o);
        const std::string parent = "demo_" + std::to_string(written);
        writer.write(written++, labelled.episode, digest);
        ++summary.labelled;
        summary.succeeded += labelled.success ? 1 : 0;
        summary.frames += static_cast<long>(labelled.episode.record.frames.size());
        for (const auto& camera : labelled.episode.images) {
          summary.images += static_cast<long>(camera.size());
          demo_images += static_cast<long>(camera.size());
        }
        ModeStats& demos = stats.modes[kDemos];
        ++demos.accepted;
        demos.frames += static_cast<long>(labelled.episode.record.frames.size());
        const EventLog& ev = labelled.episode.record.events;
        auto frame_of = [&ev](const char* type) {
          const auto e = ev.first(type);
          return e ? e->frame : -1;
        };
        const int contact = frame_of("contact"), lift = frame_of("lift_off"), release = frame_of("release");
        std::string outcome;
        for (const auto& [k, v] : labelled.episode.notes)
          if (v > 0) outcome += (outcome.empty() ? "" : ", ") + k;
        entry.update({{"dataset_demo", parent},
                      {"frames", labelled.episode.record.frames.size()},
                      {"contact_frame", contact}, {"lift_off_frame", lift}, {"release_frame", release},
                      {"outcome", labelled.episode.notes}, {"success", labelled.success},
                      {"model_changes", labelled.changes}});
        auto f = [](int v) { return v < 0 ? std::string("-") : std::to_string(v); };
        md << "| " << name << " | " << labelled.episode.record.frames.size() << " | " << f(contact) << " | " << f(lift)
           << " | " << f(release) << " | " << (outcome.empty() ? "none" : outcome) << " | "
           << (labelled.success ? "yes" : "no") << " | " << labelled.changes.size() << " | |\n";
        log(name + ": " + std::to_string(labelled.episode.record.frames.size()) + " frames, " +
            (labelled.success ? "success" : "no success") + " by the tracker");
        if (branching.set) {
          Json branches = Json::array();
          try {
            const std::string what = "'" + r.demos + "' " + name;
            const BranchWindow window = branch_window(labelled, what);
            const int k = r.branch_frame >= 0 ? r.branch_frame : default_branch_frame(window);
            const WorldFactory factory(world, labelled.world.robot);
            EpisodeOptions eo = o.episode;
            eo.frame_hz = 1.0 / labelled.episode.record.frame_dt;  // a branch keeps its demo's frame rate
            eo.grasp_views = 0;                                     // and goes for its demo's grasp
            check_frame_rate(eo, factory.control_hz());
            const EpisodeStart start = branch_start(labelled, k, parent, factory.timestep(), what);
            DemoGrasp grasp(labelled, window, k);
            const EpisodeRunner runner(factory, eo);
            for (size_t m = 0; m < r.branch_modes.size(); ++m) {
              const std::string& mode = r.branch_modes[m];
              ModeStats& branch_stats = stats.modes[mode];
              ++branch_stats.target;
              std::map<std::string, int> rejections;
              std::map<std::string, std::string> details;  // the first attempt's numbers per reason
              int attempts = 0;
              std::string stored;
              for (int a = 0; a < r.branch_tries && stored.empty(); ++a) {
                EpisodePlugins plugins = branching.set->episode_plugins(branching.modes[m]);
                plugins.grasp = &grasp;
                const std::uint64_t seed =
                    derive_seed(fnv1a64("branch"), labelled.episode.record.seed, fnv1a64(mode), static_cast<std::uint64_t>(a));
                const EpisodeResult ep = runner.run(seed, mode, plugins, &start);
                ++attempts;
                ++summary.branch_attempts;
                ++branch_stats.attempts;
                add_times(stats.times, ep.times);
                if (!ep.accepted) {
                  if (rejections[ep.reject_reason]++ == 0) details[ep.reject_reason] = ep.reject_detail;
                  reject(branch_stats, ep.reject_reason, ep.reject_detail);
                  continue;
                }
                stored = "demo_" + std::to_string(written);
                writer.write(written++, ep, digest);
                ++summary.branches;
                ++branch_stats.accepted;
                branch_stats.frames += static_cast<long>(ep.record.frames.size());
                summary.frames += static_cast<long>(ep.record.frames.size());
                for (const auto& camera : ep.images) summary.images += static_cast<long>(camera.size());
              }
              std::string why;
              for (const auto& [reason, n] : rejections)
                why += (why.empty() ? "" : "; ") + reason + " (" + std::to_string(n) + ")" +
                       (details[reason].empty() ? "" : ": " + details[reason]);
              branches.push_back({{"mode", mode}, {"frame", k}, {"attempts", attempts}, {"accepted", !stored.empty()},
                                  {"dataset_demo", stored}, {"rejections", rejections}});
              branch_md << "| " << name << " | " << mode << " | " << k << " | " << attempts << " | "
                        << (stored.empty() ? "no" : "yes") << " | " << (stored.empty() ? "-" : stored) << " | " << why << " |\n";
              log(name + ": branch " + mode + " at frame " + std::to_string(k) + ": " +
                  (stored.empty() ? "none of " + std::to_string(attempts) + " accepted (" + why + ")" : "accepted as " + stored));
            }
          } catch (const ConfigError& e) {
            for (const std::string& mode : r.branch_modes) {
              ModeStats& branch_stats = stats.modes[mode];
              ++branch_stats.target;
              reject(branch_stats, "demo not branched", e.what());
            }
            entry["branch_error"] = e.what();
            branch_md << "| " << name << " | | | | no | | " << e.what() << " |\n";
            log(name + ": not branched: " + e.what());
          }
          entry["branches"] = branches;
        }
      } catch (const ConfigError& e) {
        ++summary.failed;
        reject(stats.modes[kDemos], "demo not labelled", e.what());
        entry["error"] = e.what();
        md << "| " << name << " | | | | | | | | " << e.what() << " |\n";
        log(name + ": not labelled: " + e.what());
      }
      report.push_back(entry);
    }
    if (written > 0) writer.close();
  }
  const std::string json_path = (fs::path(r.out) / "label_report.json").string();
  summary.report = (fs::path(r.out) / "label_report.md").string();
  md << "\n" << summary.labelled << " labelled, " << summary.failed << " not; " << summary.succeeded
     << " succeed by the tracker's outcome.\n";
  if (branching.set)
    md << branch_md.str() << "\n" << summary.branches << " branches accepted of " << summary.branch_attempts
       << " attempts.\n";
  md << "\n" << written << " episodes written (" << summary.frames << " frames).\n";
  if (summary.labelled == 0) {
    fs::remove(pending, ec);
    write_file_atomic(summary.report, md.str());
    write_file_atomic(json_path, json_text(report, 2) + "\n");
    throw RunError("label: none of the " + std::to_string(file.demos().size()) + " demos of '" + r.demos +
                   "' could be labelled (" + summary.report + " says why)");
  }
  std::vector<EpisodeSource> sources;
  for (int i = 0; i < written; ++i) sources.push_back({pending, "demo_" + std::to_string(i)});
  assemble_shard(shard, sources, env_args_json(digest, "robosuite", frame_hz), SplitOptions{});
  fs::remove(pending, ec);
  write_file_atomic(summary.report, md.str());
  write_file_atomic(json_path, json_text(report, 2) + "\n");
  ModeStats& demos = stats.modes[kDemos];
  demos.target = demos.attempts = static_cast<int>(file.demos().size());
  for (const auto& [name, m] : stats.modes) {
    stats.accepted += m.accepted;
    stats.attempts += m.attempts;
    stats.frames += m.frames;
  }
  stats.times.renders += demo_images;  // the branches' renders are in their times
  stats.wall_seconds = seconds_since(t0);
  write_file_atomic((fs::path(r.out) / "stats.json").string(), stats_json(stats));
  write_file_atomic((fs::path(r.out) / "stats.md").string(), stats_markdown(stats));
  return summary;
}

}  // namespace densereward
