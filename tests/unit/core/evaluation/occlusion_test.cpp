// Occlusion maps: the patches that hide what a scorer reads lower its score and no others do, a
// camera's history frames are hidden with its current one, failed scores are holes (never zeros),
// and the picture is a PNG other tools read.
#include "core/evaluation/occlusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "core/common/errors.h"

namespace densereward {
namespace {

constexpr int kSize = 48;

// A grey frame with a red square at (x, y), side `side`.
Image frame_with_square(int x, int y, int side) {
  Image im;
  im.width = im.height = kSize;
  im.pixels.assign(static_cast<size_t>(kSize) * kSize * 3, 100);
  for (int r = y; r < y + side; ++r)
    for (int c = x; c < x + side; ++c)
      im.pixels[(static_cast<size_t>(r) * kSize + static_cast<size_t>(c)) * 3] = 250;
  return im;
}

// Scores the mean red of a 6x6 square at (30, 12) of one frame of one camera: camera `view`
// (0: history/current, 1: more[0]), its history frame when `history` is set, else its current one.
// With `fail_below`, a score below it is an error instead.
class SquareScorer final : public Scorer {
 public:
  SquareScorer(int view, bool history, double fail_below = -1)
      : view_(view), history_(history), fail_below_(fail_below) {}
  [[nodiscard]] int history_length() const override { return 1; }
  Result<double> score(const ScoreInput& in) override {
    ++calls;
    const ImageView& f = view_ == 0
                             ? (history_ ? in.history.at(0) : in.current)
                             : (history_ ? in.more.at(0).history.at(0) : in.more.at(0).current);
    double sum = 0;
    for (int r = 12; r < 18; ++r)
      for (int c = 30; c < 36; ++c)
        sum += f.data[static_cast<size_t>(r) * f.stride() + static_cast<size_t>(c) * 3];
    const double s = sum / (36 * 255.0);
    if (s < fail_below_) return Status::error("too dark to score");
    return s;
  }
  int calls = 0;

 private:
  int view_;
  bool history_;
  double fail_below_;
};

struct Input {
  std::vector<Image> frames;  // camera 0's history and current, camera 1's history and current
  ScoreInput in;
  Input() {
    for (int i = 0; i < 4; ++i) frames.push_back(frame_with_square(30, 12, 6));
    in.history = {frames[0].view()};
    in.current = frames[1].view();
    in.more.push_back({{frames[2].view()}, frames[3].view()});
  }
};

OcclusionOptions patches(int patch, int stride) {
  OcclusionOptions o;
  o.patch = patch;
  o.stride = stride;
  return o;
}

bool overlaps(int x, int y, int patch) {
  return x < 36 && x + patch > 30 && y < 18 && y + patch > 12;
}

TEST(Occlusion, PatchCornersReachTheFarEdge) {
  EXPECT_EQ(patch_corners(96, 16, 8), (std::vector<int>{0, 8, 16, 24, 32, 40, 48, 56, 64, 72, 80}));
  EXPECT_EQ(patch_corners(20, 16, 8), (std::vector<int>{0, 4}));
  EXPECT_EQ(patch_corners(16, 16, 8), (std::vector<int>{0}));
  EXPECT_THROW(patch_corners(16, 17, 8), ConfigError);
  EXPECT_THROW(patch_corners(16, 8, 0), ConfigError);
}

TEST(Occlusion, OnlyPatchesOverWhatTheScorerReadsLowerItsScore) {
  Input x;
  SquareScorer scorer(0, false);
  OcclusionOptions o = patches(8, 4);
  o.batch = 7;  // batches that do not divide the patches
  const std::vector<OcclusionMap> maps = occlusion_maps(scorer, x.in, o);
  ASSERT_EQ(maps.size(), 2u);
  const OcclusionMap& m = maps[0];
  EXPECT_NEAR(m.base, 250.0 / 255.0, 1e-12);
  ASSERT_EQ(m.xs.size(), 11u);
  ASSERT_EQ(m.drop.size(), 121u);
  int lowered = 0;
  for (size_t r = 0; r < m.ys.size(); ++r)
    for (size_t c = 0; c < m.xs.size(); ++c) {
      const double d = m.drop[r * m.xs.size() + c];
      if (overlaps(m.xs[c], m.ys[r], o.patch)) {
        EXPECT_GT(d, 0.0) << m.xs[c] << "," << m.ys[r];
        ++lowered;
      } else {
        EXPECT_EQ(d, 0.0) << m.xs[c] << "," << m.ys[r];
      }
    }
  EXPECT_GT(lowered, 0);
  // The strongest patch covers the whole square.
  const int s = m.strongest();
  ASSERT_GE(s, 0);
  const int sx = m.xs[static_cast<size_t>(s) % m.xs.size()],
            sy = m.ys[static_cast<size_t>(s) / m.xs.size()];
  EXPECT_TRUE(sx <= 30 && sx + 8 >= 36 && sy <= 12 && sy + 8 >= 18) << sx << "," << sy;
  // The other camera holds nothing the scorer reads.
  for (double d : maps[1].drop) EXPECT_EQ(d, 0.0);
  // Per pixel: a pixel of the square is lowered, a far corner is not.
  const std::vector<double> px = m.per_pixel();
  EXPECT_GT(px[14 * kSize + 32], 0.0);
  EXPECT_EQ(px[47 * kSize + 0], 0.0);
  // The input itself is untouched.
  EXPECT_EQ(x.frames[1].pixels, frame_with_square(30, 12, 6).pixels);
}

// A disc over what the scorer reads holds the map's strongest patch and all of the drop; a disc
// elsewhere ranks nothing (no patch on it lowers the score) and holds none of it.
TEST(Occlusion, ADiscOverWhatTheScorerReadsHoldsTheStrongestPatchAndTheDrop) {
  Input x;
  SquareScorer scorer(0, false);
  const std::vector<OcclusionMap> maps = occlusion_maps(scorer, x.in, patches(8, 4));
  const RegionShare on = region_share(maps[0], 33, 15, 3);
  EXPECT_EQ(on.best_rank, 1);
  EXPECT_EQ(on.scored, 121);
  EXPECT_GT(on.patches, 0);
  EXPECT_DOUBLE_EQ(on.positive_share, 1.0);
  const RegionShare off = region_share(maps[0], 6, 40, 4);
  EXPECT_EQ(off.best_rank, 0);
  EXPECT_GT(off.patches, 0);
  EXPECT_DOUBLE_EQ(off.positive_share, 0.0);
  // A disc grazing the square's patches ranks below the strongest: patches covering the whole square
  // lower the score more than one that covers its corner only.
  const RegionShare edge = region_share(maps[0], 26, 10, 1.5);  // of its patches, (24, 8) holds a corner of the square
  EXPECT_GT(edge.best_rank, 1);
  EXPECT_GT(edge.positive_share, 0.0);
  EXPECT_LT(edge.positive_share, 1.0);
  // Nothing lowered the other camera's score: no rank, no share.
  const RegionShare flat = region_share(maps[1], 33, 15, 3);
  EXPECT_EQ(flat.best_rank, 0);
  EXPECT_TRUE(std::isnan(flat.positive_share));
}

TEST(Occlusion, AnotherCamerasHistoryFrameIsHiddenToo) {
  Input x;
  SquareScorer scorer(1, true);
  OcclusionOptions o = patches(12, 6);
  const std::vector<OcclusionMap> maps = occlusion_maps(scorer, x.in, o);
  ASSERT_EQ(maps.size(), 2u);
  for (double d : maps[0].drop) EXPECT_EQ(d, 0.0);
  const OcclusionMap& m = maps[1];
  EXPECT_EQ(m.camera, 1);
  EXPECT_GT(m.drop[static_cast<size_t>(m.strongest())], 0.5);
}

TEST(Occlusion, FailedScoresAreHolesAndAFailingInputIsAnError) {
  Input x;
  SquareScorer scorer(0, false, 0.95);  // hiding any of the square makes it fail
  OcclusionOptions o = patches(8, 8);
  const std::vector<OcclusionMap> maps = occlusion_maps(scorer, x.in, o);
  const OcclusionMap& m = maps[0];
  EXPECT_GT(m.failed, 0);
  EXPECT_EQ(m.first_failure, "too dark to score");
  int holes = 0;
  for (size_t i = 0; i < m.drop.size(); ++i) {
    const int cx = m.xs[i % m.xs.size()], cy = m.ys[i / m.xs.size()];
    if (overlaps(cx, cy, 8)) {
      EXPECT_TRUE(std::isnan(m.drop[i]));
      ++holes;
    } else {
      EXPECT_EQ(m.drop[i], 0.0);
    }
  }
  EXPECT_EQ(holes, m.failed);
  // Pixels that only failed patches cover have no value.
  EXPECT_TRUE(std::isnan(m.per_pixel()[14 * kSize + 32]));

  Input dark;
  dark.frames[1] =
      frame_with_square(0, 40, 4);  // the scorer's square is grey: it fails on the input itself
  dark.in.current = dark.frames[1].view();
  try {
    occlusion_maps(scorer, dark.in, o);
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("the input does not score: too dark to score"),
              std::string::npos)
        << e.what();
  }
}

TEST(Occlusion, ThePictureIsAPngOfAColumnPerPanel) {
  Input x;
  SquareScorer scorer(0, false);
  OcclusionOptions o = patches(8, 4);
  OcclusionPanel p;
  p.caption = "candidate 0; score 0.98";
  p.frames = {x.in.current, x.in.more[0].current};
  p.maps = occlusion_maps(scorer, x.in, o);
  const std::string path = ::testing::TempDir() + "occlusion_picture.png";
  std::filesystem::remove(path);
  write_occlusion_picture(path, {p, p}, {"exterior", "wrist"}, 2);
  const cv::Mat im = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(im.empty());
  EXPECT_EQ(im.cols, 2 * (2 * 2 * kSize + 8));
  EXPECT_EQ(im.rows,
            2 * 15 + 4 + 2 * 2 * kSize + 22);  // the caption's two lines, the cameras, the legend
  // Beside the square, where the patches that hid it reach, the map is drawn red (OpenCV reads
  // BGR) over the grey frame; the frame itself is drawn grey there.
  const cv::Vec3b over = im.at<cv::Vec3b>(34 + 2 * 14, 2 * kSize + 2 * 28);
  const cv::Vec3b plain = im.at<cv::Vec3b>(34 + 2 * 14, 2 * 28);
  EXPECT_GT(over[2], over[1] + 50);
  EXPECT_EQ(plain[2], plain[1]);
  try {
    write_occlusion_picture("/nonexistent-dir/x.png", {p}, {"exterior", "wrist"});
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
