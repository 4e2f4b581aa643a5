// `densereward report`: a self-contained static site over a dataset and, optionally, the
// evaluations of scorers on it. index.html holds the statistics tables (readable without
// JavaScript); data/report.js holds one light record per episode; report.js pages, filters and
// opens episodes; curves/ holds one SVG reward curve per episode (and per scorer), videos/ the
// MP4 previews (hard links when the file system allows, copies otherwise). No file is fetched
// over the network and nothing needs a server: it opens from file://.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/dataset/hdf5_reader.h"

namespace densereward {

struct ReportOptions {
  std::string dataset;                 // a dataset directory written by `generate`
  std::vector<std::string> eval_dirs;  // directories written by `eval` on that dataset
  std::string out = "report";
  int page_size = 50;                  // gallery episodes per page
  bool skip_damaged = false;           // leave damaged episodes out (listed) instead of refusing
};

struct ReportSummary {
  int episodes = 0, videos = 0, curves = 0, scorers = 0;
  double seconds = 0;
  std::vector<DamagedEpisode> skipped;  // damaged episodes left out
};

// Every input is read and checked before anything is written (ConfigError naming the file, key
// or episode); a write failure is a RunError naming the file. `progress(done, total)` is called
// as episodes are written.
ReportSummary write_report(const ReportOptions& options, const std::function<void(int, int)>& progress);

// The SVG of one episode's reward (and progress) over time with its phase bands named and its
// events marked; with `predicted`, a scorer's predictions (NaN: no prediction) drawn over it.
struct CurveData {
  std::vector<float> rewards, progress;
  std::vector<signed char> phases;
  std::vector<std::pair<std::string, int>> events;  // type, frame
  int fault_event = -1;  // index into `events` of the episode's fault (drawn solid and marked); -1: none
  double fps = 20;
  std::string title;
};
std::string curve_svg(const CurveData& curve, const std::vector<double>* predicted = nullptr,
                      const std::string& predicted_name = "");

// Geometry of curve_svg's plot area, which report.js needs to place its cursor over the image.
inline constexpr int kCurveWidth = 640, kCurveHeight = 220, kCurveLeft = 40, kCurveRight = 12;

}  // namespace densereward
