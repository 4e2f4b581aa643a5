#include "core/evaluation/occlusion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/common/errors.h"
#include "core/common/image_file.h"

namespace densereward {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The frames of camera `v` of an input, oldest first, the current one last.
std::vector<ImageView> camera_frames(const ScoreInput& in, int v) {
  if (v == 0) {
    std::vector<ImageView> f = in.history;
    f.push_back(in.current);
    return f;
  }
  const CameraFrames& c = in.more.at(static_cast<size_t>(v - 1));
  std::vector<ImageView> f = c.history;
  f.push_back(c.current);
  return f;
}

void set_camera_frames(ScoreInput& in, int v, const std::vector<Image>& frames) {
  std::vector<ImageView> history;
  for (size_t i = 0; i + 1 < frames.size(); ++i) history.push_back(frames[i].view());
  if (v == 0) {
    in.history = std::move(history);
    in.current = frames.back().view();
  } else {
    CameraFrames& c = in.more[static_cast<size_t>(v - 1)];
    c.history = std::move(history);
    c.current = frames.back().view();
  }
}

Image owned_copy(const ImageView& v) {
  Image im;
  im.width = v.width;
  im.height = v.height;
  im.channels = v.channels;
  const size_t row = static_cast<size_t>(v.width) * static_cast<size_t>(v.channels);
  im.pixels.resize(row * static_cast<size_t>(v.height));
  for (int y = 0; y < v.height; ++y)
    std::copy_n(v.data + static_cast<size_t>(y) * v.stride(), row,
                im.pixels.begin() + static_cast<long>(row * static_cast<size_t>(y)));
  return im;
}

std::vector<std::uint8_t> mean_colour(const ImageView& v) {
  std::vector<double> sum(static_cast<size_t>(v.channels), 0.0);
  for (int y = 0; y < v.height; ++y) {
    const std::uint8_t* p = v.data + static_cast<size_t>(y) * v.stride();
    for (int x = 0; x < v.width; ++x)
      for (int c = 0; c < v.channels; ++c) sum[static_cast<size_t>(c)] += p[x * v.channels + c];
  }
  std::vector<std::uint8_t> out;
  const double n = static_cast<double>(v.width) * v.height;
  for (double s : sum) out.push_back(static_cast<std::uint8_t>(std::lround(s / n)));
  return out;
}

void fill_patch(Image& im, int x0, int y0, int patch, const std::vector<std::uint8_t>& colour) {
  for (int y = y0; y < std::min(im.height, y0 + patch); ++y)
    for (int x = x0; x < std::min(im.width, x0 + patch); ++x)
      for (int c = 0; c < im.channels; ++c)
        im.pixels[(static_cast<size_t>(y) * static_cast<size_t>(im.width) +
                   static_cast<size_t>(x)) *
                      static_cast<size_t>(im.channels) +
                  static_cast<size_t>(c)] = colour[static_cast<size_t>(c)];
}

// A caption's lines: cut at "; ", and between words where a line would be wider than `width` px.
std::vector<std::string> wrap_caption(const std::string& caption, int width) {
  std::vector<std::string> lines;
  std::string rest = caption;
  while (!rest.empty()) {
    const size_t cut = rest.find("; ");
    std::istringstream words(rest.substr(0, cut));
    rest = cut == std::string::npos ? "" : rest.substr(cut + 2);
    std::string current;
    for (std::string w; words >> w;) {
      const std::string longer = current.empty() ? w : current + " " + w;
      int base = 0;
      if (!current.empty() &&
          cv::getTextSize(longer, cv::FONT_HERSHEY_PLAIN, 1.0, 1, &base).width > width) {
        lines.push_back(current);
        current = w;
      } else {
        current = longer;
      }
    }
    if (!current.empty()) lines.push_back(current);
  }
  return lines;
}

}  // namespace

std::vector<int> patch_corners(int size, int patch, int stride) {
  if (patch < 1 || patch > size)
    throw ConfigError("occlusion patch " + std::to_string(patch) + " px does not fit frames of " +
                      std::to_string(size) + " px (1.." + std::to_string(size) + ")");
  if (stride < 1 || stride > size)
    throw ConfigError("occlusion stride " + std::to_string(stride) + " px is not in 1.." +
                      std::to_string(size));
  std::vector<int> out;
  for (int x = 0; x + patch <= size; x += stride) out.push_back(x);
  if (out.back() != size - patch) out.push_back(size - patch);
  return out;
}

std::vector<double> OcclusionMap::per_pixel() const {
  std::vector<double> sum(static_cast<size_t>(width) * static_cast<size_t>(height), 0.0);
  std::vector<int> count(sum.size(), 0);
  for (size_t r = 0; r < ys.size(); ++r)
    for (size_t c = 0; c < xs.size(); ++c) {
      const double d = drop[r * xs.size() + c];
      if (std::isnan(d)) continue;
      for (int y = ys[r]; y < std::min(height, ys[r] + patch); ++y)
        for (int x = xs[c]; x < std::min(width, xs[c] + patch); ++x) {
          const size_t i =
              static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x);
          sum[i] += d;
          ++count[i];
        }
    }
  for (size_t i = 0; i < sum.size(); ++i) sum[i] = count[i] ? sum[i] / count[i] : kNaN;
  return sum;
}

int OcclusionMap::strongest() const {
  int best = -1;
  for (size_t i = 0; i < drop.size(); ++i)
    if (!std::isnan(drop[i]) && (best < 0 || drop[i] > drop[static_cast<size_t>(best)]))
      best = static_cast<int>(i);
  return best;
}

RegionShare region_share(const OcclusionMap& m, double x, double y, double radius) {
  RegionShare out;
  std::vector<std::pair<double, bool>> scored;  // drop, overlaps the disc
  double positive = 0, positive_on = 0;
  for (size_t r = 0; r < m.ys.size(); ++r)
    for (size_t c = 0; c < m.xs.size(); ++c) {
      const double d = m.drop[r * m.xs.size() + c];
      if (std::isnan(d)) continue;
      // The patch covers pixels [x0, x0 + patch) x [y0, y0 + patch): the point of it nearest the
      // disc's centre, against the radius.
      const double x0 = m.xs[c], y0 = m.ys[r];
      const double nx = std::clamp(x, x0, x0 + m.patch), ny = std::clamp(y, y0, y0 + m.patch);
      const bool on = std::hypot(nx - x, ny - y) <= radius;
      scored.emplace_back(d, on);
      positive += std::max(d, 0.0);
      if (on) {
        ++out.patches;
        positive_on += std::max(d, 0.0);
      }
    }
  out.scored = static_cast<int>(scored.size());
  // The strongest patch on the disc, ranked as competitions are (1 + the patches that lowered the
  // score more), and only when it lowered the score at all: hiding it must matter to rank.
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& [d, on] : scored)
    if (on) best = std::max(best, d);
  if (best > 0)
    out.best_rank = 1 + static_cast<int>(std::count_if(scored.begin(), scored.end(),
                                                       [&](const auto& p) { return p.first > best; }));
  out.positive_share = positive > 0 ? positive_on / positive : kNaN;
  return out;
}

std::vector<OcclusionMap> occlusion_maps(Scorer& scorer, const ScoreInput& input,
                                         const OcclusionOptions& o) {
  if (o.batch < 1) throw ConfigError("occlusion batch must be at least 1");
  const Result<double> base = scorer.score(input);
  if (!base) throw RunError("the input does not score: " + base.message());
  const int views = 1 + static_cast<int>(input.more.size());
  std::vector<OcclusionMap> maps;
  for (int v = 0; v < views; ++v) {
    const std::vector<ImageView> frames = camera_frames(input, v);
    for (const ImageView& f : frames)
      if (f.empty() || f.width != frames.back().width || f.height != frames.back().height ||
          f.channels != frames.back().channels)
        throw ConfigError("occlusion: camera " + std::to_string(v) +
                          "'s frames are empty or differ in size");
    OcclusionMap m;
    m.camera = v;
    m.width = frames.back().width;
    m.height = frames.back().height;
    m.patch = o.patch;
    m.base = *base;
    m.xs = patch_corners(m.width, o.patch, o.stride);
    m.ys = patch_corners(m.height, o.patch, o.stride);
    std::vector<Image> originals;
    std::vector<std::vector<std::uint8_t>> colours;
    for (const ImageView& f : frames) {
      originals.push_back(owned_copy(f));
      colours.push_back(mean_colour(f));
    }
    const size_t positions = m.xs.size() * m.ys.size();
    m.drop.assign(positions, kNaN);
    for (size_t first = 0; first < positions; first += static_cast<size_t>(o.batch)) {
      const size_t n = std::min(static_cast<size_t>(o.batch), positions - first);
      std::vector<std::vector<Image>> hidden(n, originals);
      std::vector<ScoreInput> inputs(n, input);
      for (size_t k = 0; k < n; ++k) {
        const size_t p = first + k;
        const int x0 = m.xs[p % m.xs.size()], y0 = m.ys[p / m.xs.size()];
        for (size_t f = 0; f < hidden[k].size(); ++f)
          fill_patch(hidden[k][f], x0, y0, o.patch, colours[f]);
        set_camera_frames(inputs[k], v, hidden[k]);
      }
      const std::vector<Result<double>> scores = scorer.score_batch(inputs);
      for (size_t k = 0; k < n && k < scores.size(); ++k) {
        if (scores[k]) {
          m.drop[first + k] = *base - *scores[k];
        } else if (m.failed++ == 0) {
          m.first_failure = scores[k].message();
        }
      }
    }
    maps.push_back(std::move(m));
  }
  return maps;
}

void write_occlusion_picture(const std::string& path, const std::vector<OcclusionPanel>& panels,
                             const std::vector<std::string>& camera_names, int scale) {
  if (panels.empty()) throw RunError("nothing to draw in '" + path + "'");
  double most = 0.0;
  for (const OcclusionPanel& p : panels)
    for (const OcclusionMap& m : p.maps)
      for (double d : m.drop)
        if (!std::isnan(d)) most = std::max(most, std::abs(d));
  const size_t views = panels[0].frames.size();
  int tile = 0, tile_h = 0;  // the largest frame, scaled
  for (const OcclusionPanel& p : panels)
    for (const ImageView& f : p.frames) {
      tile = std::max(tile, f.width * scale);
      tile_h = std::max(tile_h, f.height * scale);
    }
  const int legend = 22, gap = 8, line = 15;
  const int column = 2 * tile + gap;
  std::vector<std::vector<std::string>> captions;
  size_t most_lines = 1;
  for (const OcclusionPanel& p : panels) {
    captions.push_back(wrap_caption(p.caption, column - gap - 4));
    most_lines = std::max(most_lines, captions.back().size());
  }
  const int caption = static_cast<int>(most_lines) * line + 4;
  cv::Mat canvas(caption + static_cast<int>(views) * tile_h + legend,
                 static_cast<int>(panels.size()) * column, CV_8UC3, cv::Scalar(255, 255, 255));
  const std::array<double, 3> red{220, 30, 30}, blue{30, 70, 220};  // RGB
  for (size_t c = 0; c < panels.size(); ++c) {
    const OcclusionPanel& p = panels[c];
    const int x0 = static_cast<int>(c) * column;
    for (size_t l = 0; l < captions[c].size(); ++l)
      cv::putText(canvas, captions[c][l], cv::Point(x0 + 4, 14 + line * static_cast<int>(l)),
                  cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(0, 0, 0), 1);
    for (size_t v = 0; v < views && v < p.frames.size(); ++v) {
      const ImageView& f = p.frames[v];
      cv::Mat rgb(f.height, f.width, CV_8UC3, const_cast<std::uint8_t*>(f.data), f.stride());
      cv::Mat big;
      cv::resize(rgb, big, cv::Size(tile, tile_h), 0, 0, cv::INTER_LINEAR);
      cv::Mat over = big.clone();
      if (v < p.maps.size() && most > 0) {
        const OcclusionMap& m = p.maps[v];
        const std::vector<double> px = m.per_pixel();
        cv::Mat small(m.height, m.width, CV_64F);
        for (int y = 0; y < m.height; ++y)
          for (int x = 0; x < m.width; ++x) {
            const double d =
                px[static_cast<size_t>(y) * static_cast<size_t>(m.width) + static_cast<size_t>(x)];
            small.at<double>(y, x) = std::isnan(d) ? 0.0 : d / most;
          }
        cv::Mat weight;
        cv::resize(small, weight, cv::Size(tile, tile_h), 0, 0, cv::INTER_LINEAR);
        for (int y = 0; y < tile_h; ++y)
          for (int x = 0; x < tile; ++x) {
            const double w = weight.at<double>(y, x);
            const double a = 0.7 * std::min(1.0, std::abs(w));
            const std::array<double, 3>& col = w >= 0 ? red : blue;
            cv::Vec3b& px3 = over.at<cv::Vec3b>(y, x);
            for (int k = 0; k < 3; ++k)
              px3[k] = cv::saturate_cast<std::uint8_t>(px3[k] * (1 - a) +
                                                       col[static_cast<size_t>(k)] * a);
          }
      }
      const int y0 = caption + static_cast<int>(v) * tile_h;
      big.copyTo(canvas(cv::Rect(x0, y0, tile, tile_h)));
      over.copyTo(canvas(cv::Rect(x0 + tile, y0, tile, tile_h)));
      if (v < camera_names.size())
        cv::putText(canvas, camera_names[v], cv::Point(x0 + 4, y0 + 14), cv::FONT_HERSHEY_PLAIN,
                    1.0, cv::Scalar(255, 255, 255), 1);
    }
  }
  cv::putText(
      canvas,
      cv::format("red: hiding it lowers the score, blue: raises it; full colour = %.3f", most),
      cv::Point(4, canvas.rows - 6), cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(0, 0, 0), 1);
  cv::Mat bgr;
  cv::cvtColor(canvas, bgr, cv::COLOR_RGB2BGR);
  write_image(path, bgr);
}

}  // namespace densereward
