#include "core/pipeline/generation_stats.h"

#include <algorithm>
#include <sstream>
#include <vector>

#include "core/common/json.h"

namespace densereward {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

void add_times(StageTimes& a, const StageTimes& b) {
  a.scene += b.scene; a.grasp += b.grasp; a.ik += b.ik; a.planning += b.planning;
  a.physics += b.physics; a.rendering += b.rendering; a.labelling += b.labelling; a.plans += b.plans;
  a.plan_seconds.insert(a.plan_seconds.end(), b.plan_seconds.begin(), b.plan_seconds.end());
  a.steps += b.steps;
  a.renders += b.renders;
}

void add_slot(GenerationStats& stats, const SlotRecord& r) {
  ModeStats& ms = stats.modes[r.mode];
  ms.attempts += r.attempts;
  stats.attempts += r.attempts;
  for (const auto& [reason, n] : r.rejections) {
    ms.rejections[reason] += n;
    stats.rejections[reason] += n;
  }
  for (const auto& [reason, detail] : r.rejection_details) stats.rejection_details[reason] = detail;
  add_times(stats.times, r.times);
  const StageTimes& t = r.times;
  ms.seconds += t.scene + t.grasp + t.ik + t.planning + t.physics + t.rendering + t.labelling;
  ms.physics_seconds += t.physics;
  if (r.accepted) {
    ++ms.accepted;
    ++stats.accepted;
    ms.frames += r.frames;
    stats.frames += r.frames;
    return;
  }
  if (!r.stopped.empty()) {
    ms.stopped = r.stopped;
    return;
  }
  std::string top;
  int count = 0;
  for (const auto& [reason, n] : r.rejections)
    if (n > count) {
      count = n;
      top = reason;
    }
  const auto detail = r.rejection_details.find(top);
  ms.stopped = "stopped: episode slot " + std::to_string(r.slot) + " was rejected " + std::to_string(r.attempts) +
               " times; most common rejection: '" + top + "' (" + std::to_string(count) + "x" +
               (detail == r.rejection_details.end() ? "" : "; latest: " + detail->second) + ")";
}

std::string stats_json(const GenerationStats& s) {
  Json j;
  j["source"] = s.source;
  j["episodes"] = s.accepted;
  j["attempts"] = s.attempts;
  j["frames"] = s.frames;
  j["acceptance_rate"] = s.attempts ? double(s.accepted) / s.attempts : 0.0;
  j["wall_seconds"] = s.wall_seconds;
  j["accepted_per_second"] = s.wall_seconds > 0 ? s.accepted / s.wall_seconds : 0.0;
  Json modes = Json::object();
  for (const auto& [name, m] : s.modes)
    modes[name] = Json{{"episodes", m.accepted}, {"attempts", m.attempts}, {"frames", m.frames},
                       {"mean_length", m.accepted ? double(m.frames) / m.accepted : 0.0}, {"target", m.target},
                       {"seconds", m.seconds}, {"physics_seconds", m.physics_seconds}, {"stopped", m.stopped},
                       {"rejections", m.rejections}};
  j["modes"] = modes;
  j["rejections"] = s.rejections;
  j["rejection_details"] = s.rejection_details;
  const StageTimes& t = s.times;
  j["seconds"] = Json{{"scene", t.scene},         {"grasp", t.grasp},         {"ik", t.ik},
                      {"planning", t.planning},   {"physics", t.physics},     {"rendering", t.rendering},
                      {"labelling", t.labelling}, {"writing", s.writing_seconds}};
  j["plans"] = t.plans;
  j["median_plan_ms"] = 1000 * median(t.plan_seconds);
  j["steps"] = t.steps;
  j["renders"] = t.renders;
  j["memory_mb"] = Json{{"after_first_episode", s.rss_first_mb}, {"after_last_episode", s.rss_last_mb},
                        {"peak", s.rss_peak_mb}, {"worker_process_peak", s.worker_peak_mb}};
  j["isolation"] = s.isolation;
  j["worker_restarts"] = s.worker_restarts;
  return json_text(j, 2) + "\n";
}

std::string stats_markdown(const GenerationStats& s) {
  std::ostringstream os;
  os.precision(3);
  os << "# Dataset statistics\n\n| source | mode | episodes | frames | mean length | attempts | acceptance |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const auto& [name, m] : s.modes)
    os << "| " << s.source << " | " << name << " | " << m.accepted << " | " << m.frames << " | "
       << (m.accepted ? double(m.frames) / m.accepted : 0.0) << " | " << m.attempts << " | "
       << (m.attempts ? 100.0 * m.accepted / m.attempts : 0.0) << "% |\n";
  os << "| " << s.source << " | **all** | " << s.accepted << " | " << s.frames << " | "
     << (s.accepted ? double(s.frames) / s.accepted : 0.0) << " | " << s.attempts << " | "
     << (s.attempts ? 100.0 * s.accepted / s.attempts : 0.0) << "% |\n\n";
  os << "## Rejections\n\n| reason | count | latest detail |\n|---|---|---|\n";
  for (const auto& [r, n] : s.rejections) {
    const auto d = s.rejection_details.find(r);
    os << "| " << r << " | " << n << " | " << (d == s.rejection_details.end() ? "" : d->second) << " |\n";
  }
  if (s.rejections.empty()) os << "| (none) | 0 | |\n";
  const StageTimes& t = s.times;
  os << "\n## Time per stage (s, all attempts)\n\n| scene | grasp | IK | planning | physics | rendering | labels | "
        "writing (own thread) | wall |\n|---|---|---|---|---|---|---|---|---|\n| "
     << t.scene << " | " << t.grasp << " | " << t.ik << " | " << t.planning << " | " << t.physics << " | " << t.rendering
     << " | " << t.labelling << " | " << s.writing_seconds << " | " << s.wall_seconds
     << " |\n\nMedian planning time per request: "
     << 1000 * median(t.plan_seconds) << " ms over " << t.plans << " requests. Stage times are summed over "
        "workers; " << t.steps << " physics steps, " << t.renders << " images rendered.\n";
  if (s.rss_peak_mb > 0)
    os << "\nResident memory: " << s.rss_first_mb << " MB after the first episode, " << s.rss_last_mb
       << " MB after the last, peak " << s.rss_peak_mb << " MB.\n";
  if (s.isolation == "process")
    os << "\nWorkers ran as processes: the largest peaked at " << s.worker_peak_mb << " MB; " << s.worker_restarts
       << " were started again after a fault.\n";
  return os.str();
}

}  // namespace densereward
