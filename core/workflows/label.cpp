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
#include "core/demos/demo_labeller.h"
#include "core/scene/world_factory.h"

namespace fs = std::filesystem;

namespace densereward {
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
  fs::create_directories(r.out);
  const std::string pending = (fs::path(r.out) / ".label_pending.hdf5").string();
  const std::string digest = config.digest();
  LabelSummary summary;
  Json report = Json::array();
  std::ostringstream md;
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
        writer.write(summary.labelled, labelled.episode, digest);
        ++summary.labelled;
        summary.succeeded += labelled.success ? 1 : 0;
        summary.frames += static_cast<long>(labelled.episode.record.frames.size());
        for (const auto& camera : labelled.episode.images) summary.images += static_cast<long>(camera.size());
        const EventLog& ev = labelled.episode.record.events;
        auto frame_of = [&ev](const char* type) {
          const auto e = ev.first(type);
          return e ? e->frame : -1;
        };
        const int contact = frame_of("contact"), lift = frame_of("lift_off"), release = frame_of("release");
        std::string outcome;
        for (const auto& [k, v] : labelled.episode.notes)
          if (v > 0) outcome += (outcome.empty() ? "" : ", ") + k;
        entry.update({{"dataset_demo", "demo_" + std::to_string(summary.labelled - 1)},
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
      } catch (const ConfigError& e) {
        ++summary.failed;
        entry["error"] = e.what();
        md << "| " << name << " | | | | | | | | " << e.what() << " |\n";
        log(name + ": not labelled: " + e.what());
      }
      report.push_back(entry);
    }
    if (summary.labelled > 0) writer.close();
  }
  const std::string json_path = (fs::path(r.out) / "label_report.json").string();
  summary.report = (fs::path(r.out) / "label_report.md").string();
  md << "\n" << summary.labelled << " labelled (" << summary.frames << " frames), " << summary.failed
     << " not; " << summary.succeeded << " succeed by the tracker's outcome.\n";
  if (summary.labelled == 0) {
    fs::remove(pending, ec);
    write_file_atomic(summary.report, md.str());
    write_file_atomic(json_path, json_text(report, 2) + "\n");
    throw RunError("label: none of the " + std::to_string(file.demos().size()) + " demos of '" + r.demos +
                   "' could be labelled (" + summary.report + " says why)");
  }
  std::vector<EpisodeSource> sources;
  for (int i = 0; i < summary.labelled; ++i) sources.push_back({pending, "demo_" + std::to_string(i)});
  assemble_shard(shard, sources, env_args_json(digest, "robosuite", frame_hz), SplitOptions{});
  fs::remove(pending, ec);
  write_file_atomic(summary.report, md.str());
  write_file_atomic(json_path, json_text(report, 2) + "\n");
  // As generate's stats.json has them (densereward bench --label reads them).
  const Json stats = {{"source", "robosuite"}, {"episodes", summary.labelled}, {"failed", summary.failed},
                      {"frames", summary.frames}, {"renders", summary.images}, {"wall_seconds", seconds_since(t0)}};
  write_file_atomic((fs::path(r.out) / "stats.json").string(), json_text(stats, 2) + "\n");
  return summary;
}

}  // namespace densereward
