#include "core/dataset/previews.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "core/common/errors.h"
#include "core/common/image_file.h"

namespace densereward {
namespace {

// Phase bands: distinct fills, and each band also carries its name, so the plot reads without
// colour.
const cv::Scalar kPhaseColour[kPhaseCount] = {
    {235, 225, 215}, {215, 235, 240}, {215, 240, 220}, {240, 225, 245}, {210, 230, 250}, {230, 230, 230}};

// Draws the plot into `canvas`; `cursor` >= 0 marks the current frame.
void draw_plot(cv::Mat& canvas, const EpisodeResult& ep, int cursor) {
  const auto& frames = ep.record.frames;
  canvas.setTo(cv::Scalar(255, 255, 255));
  const int W = canvas.cols, H = canvas.rows, left = 34, right = 8, top = 18, bottom = 18;
  const int n = std::max<int>(static_cast<int>(frames.size()), 2);
  auto X = [&](double i) { return left + static_cast<int>((W - left - right) * i / (n - 1)); };
  auto Y = [&](double v) { return top + static_cast<int>((H - top - bottom) * (1.0 - v)); };
  // Phase bands with names.
  size_t start = 0;
  for (size_t i = 1; i <= frames.size(); ++i) {
    if (i < frames.size() && frames[i].phase == frames[start].phase) continue;
    const int p = static_cast<int>(frames[start].phase);
    cv::rectangle(canvas, cv::Point(X(static_cast<double>(start)), top), cv::Point(X(static_cast<double>(i - 1)), H - bottom),
                  kPhaseColour[p], cv::FILLED);
    cv::putText(canvas, phase_name(frames[start].phase), cv::Point(X(static_cast<double>(start)) + 2, H - 5),
                cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
    start = i;
  }
  // Axes and grid.
  for (double v : {0.0, 0.5, 1.0}) {
    cv::line(canvas, cv::Point(left, Y(v)), cv::Point(W - right, Y(v)), cv::Scalar(200, 200, 200), 1);
    cv::putText(canvas, cv::format("%.1f", v), cv::Point(4, Y(v) + 4), cv::FONT_HERSHEY_PLAIN, 0.8,
                cv::Scalar(80, 80, 80), 1, cv::LINE_AA);
  }
  // Events: vertical markers with their type.
  // Event names alternate between two rows inside the plot so that close events stay readable.
  int label_row = 0;
  for (const Event& e : ep.record.events.all()) {
    const int x = X(e.frame);
    cv::line(canvas, cv::Point(x, top), cv::Point(x, H - bottom), cv::Scalar(120, 120, 120), 1, cv::LINE_4);
    cv::putText(canvas, e.type, cv::Point(x + 2, top + 10 + 11 * label_row), cv::FONT_HERSHEY_PLAIN, 0.7,
                cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
    label_row = (label_row + 1) % 2;
  }
  // Progress (thin, grey) and reward (thick, dark blue).
  for (size_t i = 1; i < frames.size(); ++i) {
    cv::line(canvas, cv::Point(X(static_cast<double>(i - 1)), Y(frames[i - 1].progress)),
             cv::Point(X(static_cast<double>(i)), Y(frames[i].progress)), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
    cv::line(canvas, cv::Point(X(static_cast<double>(i - 1)), Y(frames[i - 1].reward)),
             cv::Point(X(static_cast<double>(i)), Y(frames[i].reward)), cv::Scalar(140, 60, 20), 2, cv::LINE_AA);
  }
  if (cursor >= 0) {
    cv::line(canvas, cv::Point(X(cursor), top), cv::Point(X(cursor), H - bottom), cv::Scalar(30, 30, 200), 1);
    cv::putText(canvas, cv::format("r=%.3f", frames[static_cast<size_t>(cursor)].reward),
                cv::Point(std::min(X(cursor) + 3, W - 60), Y(frames[static_cast<size_t>(cursor)].reward) - 4),
                cv::FONT_HERSHEY_PLAIN, 0.9, cv::Scalar(30, 30, 200), 1, cv::LINE_AA);
  }
  cv::putText(canvas, ep.record.failure_mode + ": reward (blue), progress (grey)", cv::Point(left, 11),
              cv::FONT_HERSHEY_PLAIN, 0.8, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
}

}  // namespace

void write_reward_plot(const std::string& path, const EpisodeResult& ep) {
  cv::Mat canvas(220, 640, CV_8UC3);
  draw_plot(canvas, ep, -1);
  write_image(path, canvas);
}

void write_preview_video(const std::string& path, const EpisodeResult& ep, double fps) {
  const auto& frames = ep.record.frames;
  if (frames.empty() || ep.images.empty() || ep.images[0].empty()) return;
  int width = 0, height = 0;
  for (const auto& cam : ep.images) {
    width += cam[0].width;
    height = std::max(height, cam[0].height);
  }
  width += width % 2;  // H.264 wants even sizes
  const int plot_h = 140;
  cv::VideoWriter video(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps,
                        cv::Size(width, height + plot_h));
  if (!video.isOpened())
    video.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(width, height + plot_h));
  if (!video.isOpened()) throw RunError("cannot open video writer for '" + path + "'");
  cv::Mat canvas(height + plot_h, width, CV_8UC3);
  cv::Mat plot(plot_h, width, CV_8UC3);
  for (size_t t = 0; t < frames.size(); ++t) {
    canvas.setTo(cv::Scalar(0, 0, 0));
    int x = 0;
    for (const auto& cam : ep.images) {
      const Image& im = cam[std::min(t, cam.size() - 1)];
      cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.pixels.data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      bgr.copyTo(canvas(cv::Rect(x, 0, im.width, im.height)));
      x += im.width;
    }
    cv::putText(canvas, cv::format("%s  t=%.2fs", phase_name(frames[t].phase), frames[t].time), cv::Point(6, 16),
                cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    draw_plot(plot, ep, static_cast<int>(t));
    plot.copyTo(canvas(cv::Rect(0, height, width, plot_h)));
    video.write(canvas);
  }
  video.release();
}

}  // namespace densereward
