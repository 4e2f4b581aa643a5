#include "core/report/html_report.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include "core/common/errors.h"
#include "core/common/files.h"
#include "core/common/json.h"
#include "core/dataset/hdf5_reader.h"
#include "core/report/report_assets.h"
#include "densereward/episode.h"

namespace fs = std::filesystem;
using json = densereward::Json;  // ordered: keys stay in the order they are set

namespace densereward {
namespace {

// The events that can mark where an episode went wrong.
bool is_fault(const std::string& type) {
  return type == events::kCollision || type == events::kMissedGrasp || type == events::kDrop;
}

// Where an episode went wrong, by its failure mode's own account: the frame the mode named as the
// failure for its reward curve (the "failure" anchor), with the event recorded there (the first
// fault-type event at that frame, else the first event at it; -1 when none). An episode whose mode
// names no failure (success, smooth) has no fault, whatever it touched. Datasets written before
// the anchors were stored fall back to the first collision, missed grasp or drop of a non-success
// episode. The gallery's badge, its phase filter and the solid line of the curve all use this.
struct Fault {
  std::string type;  // the event's type, or the mode's name when no event lies at the frame
  int frame = 0;
  int event = -1;    // index into the episode's events
};
std::optional<Fault> episode_fault(const EpisodeSummary& e) {
  if (!e.curve_anchors) {
    if (e.failure_mode == "success") return std::nullopt;
    for (size_t k = 0; k < e.events.size(); ++k)
      if (is_fault(e.events[k].type)) return Fault{e.events[k].type, e.events[k].frame, static_cast<int>(k)};
    return std::nullopt;
  }
  const auto anchor = e.curve_anchors->find("failure");
  if (anchor == e.curve_anchors->end()) return std::nullopt;
  Fault f{e.failure_mode, anchor->second, -1};
  for (int pass = 0; pass < 2 && f.event < 0; ++pass)
    for (size_t k = 0; k < e.events.size() && f.event < 0; ++k)
      if (e.events[k].frame == f.frame && (pass == 1 || is_fault(e.events[k].type))) {
        f.type = e.events[k].type;
        f.event = static_cast<int>(k);
      }
  return f;
}

std::string html(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "&ndash;";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// A name usable as a folder: letters, digits, '-', '_' and '.'; anything else becomes '_'.
std::string safe_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out.empty() ? "scorer" : out;
}

json read_json(const fs::path& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot read '" + path.string() + "' (" + what + ")");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw ConfigError("'" + path.string() + "' is not valid JSON (" + what + "): " + e.what());
  }
}

// One scorer's evaluation, checked against the dataset.
struct ReportEvaluation {
  std::string name, folder, dir;
  json summary;  // mae, voc, pearson, errors
  std::map<int, std::vector<double>> predicted;
  std::map<int, std::pair<double, double>> scores;  // episode -> (mae, pearson)
};

ReportEvaluation read_evaluation(const std::string& dir, const DatasetReader& data) {
  const fs::path file = fs::path(dir) / "eval.json";
  if (!fs::exists(file))
    throw ConfigError("'" + file.string() + "' not found: --eval takes a directory written by `densereward eval`");
  const json j = read_json(file, "an evaluation");
  ReportEvaluation ev;
  ev.dir = dir;
  try {
    ev.name = j.at("scorer").get<std::string>();
    ev.summary["mae"] = j.at("mae");
    ev.summary["voc"] = j.value("voc", json());  // null: not measured
    ev.summary["pearson"] = j.value("pearson", json());
    ev.summary["errors"] = j.value("errors", 0);
    std::map<int, int> frames;
    for (const EpisodeSummary& e : data.episodes()) frames[e.index] = e.frames;
    for (const json& e : j.at("episodes")) {
      const int index = e.at("episode").get<int>();
      const auto it = frames.find(index);
      if (it == frames.end())
        throw ConfigError("'" + file.string() + "' scores episode " + std::to_string(index) +
                          ", which dataset '" + data.dir() + "' does not hold: was it evaluated on another dataset?");
      std::vector<double> p;
      if (e.contains("predicted"))
        for (const json& v : e.at("predicted")) p.push_back(v.is_null() ? std::nan("") : v.get<double>());
      else
        throw ConfigError("'" + file.string() + "' has no per-frame predictions (key 'episodes[].predicted'); "
                          "rerun `densereward eval` with this version");
      if (static_cast<int>(p.size()) != it->second)
        throw ConfigError("'" + file.string() + "': episode " + std::to_string(index) + " has " +
                          std::to_string(p.size()) + " predictions but " + std::to_string(it->second) +
                          " frames in the dataset: was it evaluated on another dataset?");
      ev.predicted[index] = std::move(p);
      auto num = [](const json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
      ev.scores[index] = {num(e.at("mae")), num(e.value("pearson", json()))};
    }
  } catch (const json::exception& e) {
    throw ConfigError("'" + file.string() + "' is not an evaluation written by `densereward eval`: " + e.what());
  }
  return ev;
}

double frame_hz_of(const fs::path& dataset) {
  const fs::path cfg = dataset / "config.yaml";
  if (!fs::exists(cfg)) return 20.0;
  try {
    const YAML::Node n = YAML::LoadFile(cfg.string());
    if (n["episode"] && n["episode"]["frame_hz"]) return n["episode"]["frame_hz"].as<double>();
  } catch (const YAML::Exception& e) {
    throw ConfigError("'" + cfg.string() + "' cannot be read: " + e.what());
  }
  return 20.0;
}

// ---- index.html -------------------------------------------------------------------------------

// The paper's Table 3 shape: episodes per source and mode, frames; then acceptance and
// rejections from stats.json when the dataset has one.
std::string overview_html(const DatasetReader& data, const json& stats, const std::string& stats_file) {
  std::set<std::string> modes, sources;
  std::map<std::string, std::map<std::string, int>> count;
  std::map<std::string, long> frames;
  long all_frames = 0;
  for (const EpisodeSummary& e : data.episodes()) {
    modes.insert(e.failure_mode);
    sources.insert(e.source);
    ++count[e.source][e.failure_mode];
    frames[e.source] += e.frames;
    all_frames += e.frames;
  }
  std::ostringstream os;
  os << "<section id=\"overview\" aria-labelledby=\"overview-h\">\n<h2 id=\"overview-h\">Overview</h2>\n"
     << "<p>" << data.episodes().size() << " episodes, " << all_frames << " labelled frames, from <code>"
     << html(fs::path(data.dir()).filename().string()) << "</code>.</p>\n"
     << "<table class=\"stats\"><caption>Episodes per source and failure mode</caption>\n<thead><tr><th scope=\"col\">source</th>";
  for (const auto& m : modes) os << "<th scope=\"col\">" << html(m) << "</th>";
  os << "<th scope=\"col\">episodes</th><th scope=\"col\">frames</th></tr></thead>\n<tbody>";
  std::map<std::string, int> col_total;
  for (const auto& s : sources) {
    int row = 0;
    os << "<tr><th scope=\"row\">" << html(s) << "</th>";
    for (const auto& m : modes) {
      const int n = count[s][m];
      row += n;
      col_total[m] += n;
      os << "<td>" << n << "</td>";
    }
    os << "<td>" << row << "</td><td>" << frames[s] << "</td></tr>\n";
  }
  os << "</tbody><tfoot><tr><th scope=\"row\">all</th>";
  for (const auto& m : modes) os << "<td>" << col_total[m] << "</td>";
  os << "<td>" << data.episodes().size() << "</td><td>" << all_frames << "</td></tr></tfoot></table>\n";

  if (!stats.is_null()) {
    try {
      os << "<table class=\"stats\"><caption>Acceptance per mode (" << html(stats.value("source", std::string()))
         << ", from stats.json)</caption>\n<thead><tr><th scope=\"col\">mode</th><th scope=\"col\">accepted</th>"
            "<th scope=\"col\">attempts</th><th scope=\"col\">acceptance</th><th scope=\"col\">mean length</th>"
            "<th scope=\"col\">most common rejections</th></tr></thead>\n<tbody>";
      for (const auto& [name, m] : stats.at("modes").items()) {
        const int acc = m.value("episodes", 0), att = m.value("attempts", 0);
        std::vector<std::pair<int, std::string>> rej;
        const json mode_rejections = m.value("rejections", json::object());
        for (const auto& [r, n] : mode_rejections.items()) rej.push_back({-n.get<int>(), r});
        std::sort(rej.begin(), rej.end());
        std::string top;
        for (size_t k = 0; k < rej.size() && k < 3; ++k)
          top += (k ? "; " : "") + html(rej[k].second) + " (" + std::to_string(-rej[k].first) + ")";
        os << "<tr><th scope=\"row\">" << html(name) << "</th><td>" << acc << "</td><td>" << att << "</td><td>"
           << (att ? fixed(100.0 * acc / att, 1) + "%" : "&ndash;") << "</td><td>"
           << fixed(m.value("mean_length", 0.0), 1) << "</td><td>" << (top.empty() ? "none" : top) << "</td></tr>\n";
      }
      os << "</tbody></table>\n<table class=\"stats\"><caption>Rejection reasons, all modes</caption>\n"
            "<thead><tr><th scope=\"col\">reason</th><th scope=\"col\">count</th></tr></thead>\n<tbody>";
      std::vector<std::pair<int, std::string>> rej;
      const json all_rejections = stats.value("rejections", json::object());
      for (const auto& [r, n] : all_rejections.items()) rej.push_back({-n.get<int>(), r});
      std::sort(rej.begin(), rej.end());
      for (const auto& [n, r] : rej) os << "<tr><td>" << html(r) << "</td><td>" << -n << "</td></tr>\n";
      if (rej.empty()) os << "<tr><td>none</td><td>0</td></tr>\n";
      os << "</tbody></table>\n";
    } catch (const json::exception& e) {
      throw ConfigError("'" + stats_file + "' is not a statistics file written by `densereward generate`: " + e.what());
    }
  }
  os << "</section>\n";
  return os.str();
}

// The paper's Table 1 shape: MAE per source and mode for each scorer, VOC on successes.
std::string evaluation_html(const std::vector<ReportEvaluation>& evals) {
  if (evals.empty()) return "";
  std::set<std::string> modes;
  std::vector<std::string> sources;
  for (const ReportEvaluation& ev : evals)
    for (const auto& [src, m] : ev.summary.at("mae").items()) {
      if (src != "all" && std::find(sources.begin(), sources.end(), src) == sources.end()) sources.push_back(src);
      for (const auto& [mode, v] : m.items())
        if (mode != "all") modes.insert(mode);
    }
  std::sort(sources.begin(), sources.end());
  if (sources.size() != 1) sources.push_back("all");  // with one source its columns are the "all" ones
  std::ostringstream os;
  os << "<section id=\"evaluation\" aria-labelledby=\"evaluation-h\">\n<h2 id=\"evaluation-h\">Evaluation</h2>\n"
     << "<div class=\"wide\"><table class=\"stats\"><caption>Mean absolute error of each scorer per source and failure mode "
        "(lower is better); VOC: value-order correlation on successful episodes (higher is better)</caption>\n"
        "<thead><tr><th scope=\"col\" rowspan=\"2\">scorer</th>";
  for (const auto& s : sources) os << "<th scope=\"colgroup\" colspan=\"" << modes.size() + 1 << "\">" << html(s) << "</th>";
  os << "<th scope=\"col\" rowspan=\"2\">VOC</th><th scope=\"col\" rowspan=\"2\">frames failed</th></tr>\n<tr>";
  for (size_t k = 0; k < sources.size(); ++k) {
    for (const auto& m : modes) os << "<th scope=\"col\">" << html(m) << "</th>";
    os << "<th scope=\"col\">all</th>";
  }
  os << "</tr></thead>\n<tbody>";
  for (const ReportEvaluation& ev : evals) {
    os << "<tr><th scope=\"row\">" << html(ev.folder) << "</th>";
    const json& mae = ev.summary.at("mae");
    for (const auto& s : sources) {
      std::vector<std::string> cols(modes.begin(), modes.end());
      cols.push_back("all");
      for (const auto& m : cols) {
        const bool has = mae.contains(s) && mae.at(s).contains(m) && mae.at(s).at(m).is_number();
        os << "<td>" << (has ? fixed(mae.at(s).at(m).get<double>(), 3) : "&ndash;") << "</td>";
      }
    }
    const json& voc = ev.summary.at("voc");
    os << "<td>" << (voc.is_number() ? fixed(voc.get<double>(), 3) : "n/a") << "</td><td>" << ev.summary.value("errors", 0)
       << "</td></tr>\n";
  }
  os << "</tbody></table></div>\n"
     << "<h3 id=\"worst-h\">Episodes by error, worst first</h3>\n"
     << "<div class=\"controls\"><label for=\"worst-scorer\">Scorer</label> <select id=\"worst-scorer\"></select></div>\n"
     << "<div id=\"worst\" aria-live=\"polite\"></div>\n<nav class=\"pager\" id=\"worst-pager\" aria-label=\"worst episodes pages\"></nav>\n"
     << "</section>\n";
  return os.str();
}

std::string index_html(const std::string& overview, const std::string& evaluation, const std::string& title) {
  std::ostringstream os;
  os << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
        "<title>DenseReward report: " << html(title) << "</title>\n"
        "<link rel=\"stylesheet\" href=\"report.css\">\n</head>\n<body>\n"
        "<a class=\"skip\" href=\"#gallery\">Skip to the gallery</a>\n"
        "<header><h1>DenseReward report: " << html(title) << "</h1>\n<nav aria-label=\"sections\"><ul>"
        "<li><a href=\"#overview\">Overview</a></li><li><a href=\"#gallery\">Gallery</a></li>"
     << (evaluation.empty() ? "" : "<li><a href=\"#evaluation\">Evaluation</a></li>")
     << "</ul></nav></header>\n<main>\n" << overview
     << "<section id=\"gallery\" aria-labelledby=\"gallery-h\">\n<h2 id=\"gallery-h\">Gallery</h2>\n"
        "<noscript><p>The gallery needs JavaScript; the tables and the files under curves/ and "
        "videos/ do not.</p></noscript>\n"
        "<form class=\"controls\" id=\"filters\" onsubmit=\"return false\">\n"
        "<label for=\"f-source\">Source</label> <select id=\"f-source\"></select>\n"
        "<label for=\"f-mode\">Failure mode</label> <select id=\"f-mode\"></select>\n"
        "<label for=\"f-phase\">Fault in phase</label> <select id=\"f-phase\"></select>\n"
        "<label for=\"f-text\">Instruction contains</label> <input id=\"f-text\" type=\"search\">\n"
        "</form>\n<p id=\"gallery-count\" aria-live=\"polite\"></p>\n"
        "<nav class=\"pager\" id=\"gallery-pager-top\" aria-label=\"gallery pages (top)\"></nav>\n"
        "<div id=\"cards\" class=\"cards\"></div>\n"
        "<nav class=\"pager\" id=\"gallery-pager\" aria-label=\"gallery pages\"></nav>\n</section>\n"
     << evaluation
     << "<section id=\"detail\" hidden aria-labelledby=\"detail-h\" tabindex=\"-1\"></section>\n"
        "</main>\n<footer><p>Written by <code>densereward report</code>. Phases are named in every "
        "plot; the fault (the frame where the episode's failure mode says it failed) is drawn as a "
        "solid marked line, other events dashed.</p></footer>\n"
        "<script src=\"data/report.js\"></script>\n<script src=\"report.js\"></script>\n</body>\n</html>\n";
  return os.str();
}

// "x,y " with one decimal: std::to_chars, several times faster than ostream formatting, which
// dominated the time of a 10,000-episode report.
void point(std::ostringstream& os, double x, double y) {
  char buf[48];
  char* p = std::to_chars(buf, buf + 20, x, std::chars_format::fixed, 1).ptr;
  *p++ = ',';
  p = std::to_chars(p, p + 20, y, std::chars_format::fixed, 1).ptr;
  *p++ = ' ';
  os.write(buf, p - buf);
}

}  // namespace

// ---- SVG curves -------------------------------------------------------------------------------

std::string curve_svg(const CurveData& c, const std::vector<double>* predicted, const std::string& predicted_name) {
  // Hand-written SVG: a few rectangles, lines and one or two polylines per plot. A plotting
  // library would add a dependency and still need this layout; SVG text keeps phases readable
  // without colour and scales cleanly in the browser.
  constexpr int W = kCurveWidth, H = kCurveHeight, L = kCurveLeft, R = kCurveRight, T = 30, B = 36;
  static const char* const kFill[kPhaseCount] = {"#eef3f8", "#f6efe6", "#eaf5ea", "#f3ecf6", "#e8f1f6", "#f1f1f1"};
  const int n = std::max<int>(static_cast<int>(c.rewards.size()), 2);
  auto X = [&](double i) { return L + (W - L - R) * i / (n - 1); };
  auto Y = [&](double v) { return T + (H - T - B) * (1.0 - std::clamp(v, 0.0, 1.0)); };
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  std::string label = c.title + ": reward over time";
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << W << " " << H << "\" width=\"" << W
     << "\" height=\"" << H << "\" role=\"img\" aria-label=\"" << html(label) << "\" font-family=\"sans-serif\">\n"
     << "<title>" << html(label) << "</title>\n<rect width=\"" << W << "\" height=\"" << H << "\" fill=\"#fff\"/>\n";
  // Phase bands, each named below the axis.
  size_t start = 0;
  for (size_t i = 1; i <= c.phases.size(); ++i) {
    if (i < c.phases.size() && c.phases[i] == c.phases[start]) continue;
    const int p = std::clamp<int>(c.phases[start], 0, kPhaseCount - 1);
    const double x0 = X(static_cast<double>(start)), x1 = X(static_cast<double>(i - 1 < start ? start : i - 1));
    os << "<rect x=\"" << x0 << "\" y=\"" << T << "\" width=\"" << std::max(x1 - x0, 0.5) << "\" height=\""
       << H - T - B << "\" fill=\"" << kFill[p] << "\"><title>phase " << phase_name(static_cast<Phase>(p))
       << ", frames " << start << "-" << i - 1 << "</title></rect>\n"
       << "<line x1=\"" << x0 << "\" y1=\"" << T << "\" x2=\"" << x0 << "\" y2=\"" << H - B + 4
       << "\" stroke=\"#999\" stroke-width=\"0.6\"/>\n";
    if (x1 - x0 > 22)
      os << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << H - B + 13 << "\" font-size=\"10\" text-anchor=\"middle\" "
         << "fill=\"#333\">" << phase_name(static_cast<Phase>(p)) << "</text>\n";
    start = i;
  }
  // Axes: reward 0, 0.5, 1 and time ticks in seconds.
  for (double v : {0.0, 0.5, 1.0})
    os << "<line x1=\"" << L << "\" y1=\"" << Y(v) << "\" x2=\"" << W - R << "\" y2=\"" << Y(v)
       << "\" stroke=\"#ccc\" stroke-width=\"0.6\"/><text x=\"" << L - 4 << "\" y=\"" << Y(v) + 3.5
       << "\" font-size=\"10\" text-anchor=\"end\" fill=\"#333\">" << v << "</text>\n";
  const double seconds = (n - 1) / std::max(c.fps, 1e-6);
  const double step = seconds > 20 ? 5 : seconds > 8 ? 2 : 1;
  for (double s = 0; s <= seconds + 1e-9; s += step)
    os << "<text x=\"" << X(s * c.fps) << "\" y=\"" << H - 6 << "\" font-size=\"9\" text-anchor=\"middle\" fill=\"#555\">"
       << s << " s</text>\n";
  // Events: faults solid and labelled in bold with a marker; the others dashed. Labels take one
  // of three rows so that events close together stay readable.
  int row = 0;
  for (size_t k = 0; k < c.events.size(); ++k) {
    const auto& [type, frame] = c.events[k];
    const double x = X(frame);
    const bool fault = static_cast<int>(k) == c.fault_event;
    os << "<g class=\"event" << (fault ? " fault" : "") << "\"><title>" << html(type) << " at frame " << frame << " ("
       << frame / std::max(c.fps, 1e-6) << " s)</title><line x1=\"" << x << "\" y1=\"" << T - 2 << "\" x2=\"" << x
       << "\" y2=\"" << H - B << "\" stroke=\"" << (fault ? "#b00020" : "#666") << "\" stroke-width=\""
       << (fault ? 2 : 1) << "\"" << (fault ? "" : " stroke-dasharray=\"3 2\"") << "/>";
    if (fault)
      os << "<path d=\"M" << x - 5 << " " << T - 8 << " L" << x + 5 << " " << T - 8 << " L" << x << " " << T - 1
         << " Z\" fill=\"#b00020\"/>";
    const double ty = 9 + 9 * row;
    os << "<text x=\"" << std::min(x + 3, W - 60.0) << "\" y=\"" << ty << "\" font-size=\"9\"" << (fault ? " font-weight=\"bold\"" : "")
       << " fill=\"" << (fault ? "#b00020" : "#444") << "\">" << html(fault ? type + " (fault)" : type) << "</text></g>\n";
    row = (row + 1) % 3;
  }
  auto polyline = [&](auto value, size_t count, const char* stroke, double width, const char* dash, const char* name) {
    os << "<polyline class=\"" << name << "\" fill=\"none\" stroke=\"" << stroke << "\" stroke-width=\"" << width << "\""
       << (dash[0] ? std::string(" stroke-dasharray=\"") + dash + "\"" : "") << " points=\"";
    bool gap = true;
    for (size_t i = 0; i < count; ++i) {
      const double v = value(i);
      if (std::isnan(v)) {  // a frame without a prediction: end this polyline, start another
        if (!gap) os << "\"/>\n<polyline class=\"" << name << "\" fill=\"none\" stroke=\"" << stroke
                     << "\" stroke-width=\"" << width << "\" points=\"";
        gap = true;
        continue;
      }
      point(os, X(static_cast<double>(i)), Y(v));
      gap = false;
    }
    os << "\"/>\n";
  };
  polyline([&](size_t i) { return static_cast<double>(c.progress[i]); }, c.progress.size(), "#888", 1, "4 3", "progress");
  polyline([&](size_t i) { return static_cast<double>(c.rewards[i]); }, c.rewards.size(), "#1f4e9c", 2.5, "", "reward");
  if (predicted)
    polyline([&](size_t i) { return (*predicted)[i]; }, predicted->size(), "#d35400", 2, "6 3", "predicted");
  // Legend inside the plot's top-left corner (every curve starts low, so it hides nothing there;
  // above the plot it collided with event labels), on a white box.
  std::vector<std::tuple<const char*, double, const char*, std::string>> entries{
      {"#1f4e9c", 2.5, "", predicted ? "label" : "reward"}, {"#888", 1, "4 3", "progress"}};
  if (predicted) entries.emplace_back("#d35400", 2, "6 3", predicted_name);
  double lx = L + 6, box = 0;
  for (const auto& e : entries) box += 21 + 6.0 * static_cast<double>(std::get<3>(e).size()) + 8;
  os << "<rect x=\"" << L + 2 << "\" y=\"" << T + 2 << "\" width=\"" << box << "\" height=\"14\" fill=\"#fff\" "
     << "fill-opacity=\"0.85\"/>\n";
  for (const auto& [stroke, width, dash, name] : entries) {
    os << "<line x1=\"" << lx << "\" y1=\"" << T + 9 << "\" x2=\"" << lx + 16 << "\" y2=\"" << T + 9 << "\" stroke=\"" << stroke
       << "\" stroke-width=\"" << width << "\"" << (dash[0] ? std::string(" stroke-dasharray=\"") + dash + "\"" : "")
       << "/><text x=\"" << lx + 19 << "\" y=\"" << T + 12 << "\" font-size=\"9\" fill=\"#222\">" << html(name) << "</text>\n";
    lx += 21 + 6.0 * static_cast<double>(name.size()) + 8;
  }
  os << "</svg>\n";
  return os.str();
}

namespace {

// One episode of the report: its curve SVGs (labels, and each evaluation's predictions), its video
// linked in, and its light record for the gallery.
json episode_record(const EpisodeSummary& e, const fs::path& dataset, const fs::path& out, double fps,
                    const std::vector<ReportEvaluation>& evals, ReportSummary& summary) {
  const std::string demo = "demo_" + std::to_string(e.index);
  CurveData curve;
  curve.rewards = e.rewards;
  curve.progress = e.progress;
  curve.phases.assign(e.phases.begin(), e.phases.end());
  for (const Event& ev : e.events) curve.events.push_back({ev.type, ev.frame});
  const std::optional<Fault> fault = episode_fault(e);
  if (fault) curve.fault_event = fault->event;
  curve.fps = fps;
  curve.title = demo + " (" + e.failure_mode + ")";
  write_file_atomic((out / "curves" / (demo + ".svg")).string(), curve_svg(curve));
  ++summary.curves;
  const fs::path video = dataset / "previews" / (demo + ".mp4");
  const bool has_video = fs::exists(video);
  if (has_video) {
    link_or_copy(video.string(), (out / "videos" / (demo + ".mp4")).string());
    ++summary.videos;
  }
  json rec;
  rec["i"] = e.index;
  rec["source"] = e.source;
  rec["mode"] = e.failure_mode;
  rec["seed"] = e.seed;
  rec["frames"] = e.frames;
  rec["instruction"] = e.instruction;
  rec["object"] = e.object;
  rec["container"] = e.container;
  rec["video"] = has_video;
  json evs = json::array();
  for (const Event& ev : e.events) evs.push_back({ev.type, ev.frame, ev.detail});
  rec["events"] = std::move(evs);
  rec["fault"] = nullptr;
  if (fault) {
    const int f = std::clamp(fault->frame, 0, std::max(e.frames - 1, 0));
    const std::string phase = e.phases.empty() ? "" : phase_name(static_cast<Phase>(e.phases[static_cast<size_t>(f)]));
    rec["fault"] = {{"type", fault->type}, {"frame", fault->frame}, {"phase", phase}};
  }
  json phases = json::array();
  for (size_t t = 0; t < e.phases.size(); ++t)
    if (t == 0 || e.phases[t] != e.phases[t - 1]) phases.push_back({phase_name(static_cast<Phase>(e.phases[t])), t});
  rec["phases"] = std::move(phases);
  json scores = json::object();
  for (const ReportEvaluation& ev : evals) {
    const auto it = ev.predicted.find(e.index);
    if (it == ev.predicted.end()) continue;  // not in that evaluation's split
    CurveData c = curve;
    c.title = demo + " (" + e.failure_mode + "), " + ev.folder;
    write_file_atomic((out / "curves" / ev.folder / (demo + ".svg")).string(), curve_svg(c, &it->second, ev.folder));
    ++summary.curves;
    const auto [mae, r] = ev.scores.at(e.index);
    scores[ev.folder] = {std::isfinite(mae) ? json(mae) : json(), std::isfinite(r) ? json(r) : json()};
  }
  rec["scores"] = std::move(scores);
  return rec;
}

}  // namespace

// ---- the report -------------------------------------------------------------------------------

ReportSummary write_report(const ReportOptions& o, const std::function<void(int, int)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.page_size < 1) throw ConfigError("--page-size must be at least 1");
  // Read and check every input first: a bad one stops the run before any file is touched.
  const DatasetReader data(o.dataset, o.skip_damaged);
  const fs::path dataset(o.dataset);
  const double fps = frame_hz_of(dataset);
  const fs::path stats_file = dataset / "stats.json";
  const json stats = fs::exists(stats_file) ? read_json(stats_file, "dataset statistics") : json();
  std::vector<ReportEvaluation> evals;
  std::set<std::string> folders;
  for (const std::string& dir : o.eval_dirs) {
    ReportEvaluation ev = read_evaluation(dir, data);
    ev.folder = safe_name(ev.name);
    for (int k = 2; folders.count(ev.folder); ++k) ev.folder = safe_name(ev.name) + "_" + std::to_string(k);
    folders.insert(ev.folder);
    evals.push_back(std::move(ev));
  }
  const std::string overview = overview_html(data, stats, stats_file.string());
  const std::string evaluation = evaluation_html(evals);
  fs::path named = fs::absolute(dataset).lexically_normal();
  if (named.filename().empty()) named = named.parent_path();
  const std::string title = named.filename().string();
  const fs::path out(o.out);
  std::error_code ec;
  if (fs::exists(dataset) && fs::exists(out) && fs::equivalent(dataset, out, ec))
    throw ConfigError("--out '" + o.out + "' is the dataset directory; give the report a directory of its own");
  for (const fs::path& d : {out, out / "curves", out / "videos", out / "data"}) {
    fs::create_directories(d, ec);
    if (ec) throw RunError("cannot create report directory '" + d.string() + "': " + ec.message());
  }
  for (const ReportEvaluation& ev : evals) {
    fs::create_directories(out / "curves" / ev.folder, ec);
    if (ec) throw RunError("cannot create '" + (out / "curves" / ev.folder).string() + "': " + ec.message());
  }

  // Episodes, one at a time: curve SVGs, video links, and a light record for the gallery.
  ReportSummary summary;
  json episodes = json::array();
  const int total = static_cast<int>(data.episodes().size());
  int done = 0;
  const int step = std::max(100, total / 20);
  for (const EpisodeSummary& e : data.episodes()) {
    episodes.push_back(episode_record(e, dataset, out, fps, evals, summary));
    ++done;
    if (progress && (done % step == 0 || done == total)) progress(done, total);
  }

  json scorers = json::array();
  for (const ReportEvaluation& ev : evals) {
    std::vector<std::pair<double, int>> order;
    for (const auto& [index, s] : ev.scores) order.push_back({std::isfinite(s.first) ? -s.first : 1.0, index});
    std::sort(order.begin(), order.end());
    json worst = json::array();
    for (const auto& [neg, index] : order) worst.push_back(index);
    scorers.push_back({{"name", ev.name}, {"folder", ev.folder}, {"worst", std::move(worst)}});
  }
  json report = {{"title", title},
                 {"fps", fps},
                 {"page_size", o.page_size},
                 {"plot", {{"width", kCurveWidth}, {"left", kCurveLeft}, {"right", kCurveRight}}},
                 {"episodes", std::move(episodes)},
                 {"scorers", std::move(scorers)}};
  // A script, not a .json file: browsers refuse fetch() from file:// pages but run <script src>.
  write_file_atomic((out / "data" / "report.js").string(), "window.DR_REPORT = " + json_text(report) + ";\n");
  write_file_atomic((out / "report.css").string(), report_assets::kCss);
  write_file_atomic((out / "report.js").string(), report_assets::kJs);
  write_file_atomic((out / "index.html").string(), index_html(overview, evaluation, title));
  summary.episodes = total;
  summary.skipped = data.damaged();
  summary.scorers = static_cast<int>(evals.size());
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace densereward
