// Candidate-group files (core/dataset/candidate_groups.h): what is written reads back exactly, a
// group that does not fit the file's shape is refused, and a damaged or foreign file is an error
// naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/common/errors.h"
#include "core/dataset/candidate_groups.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

GroupShape shape() { return GroupShape{{"exterior", "wrist"}, 1, 0.2, 8}; }

CandidateGroup group(int candidates, std::uint8_t base) {
  CandidateGroup g;
  g.task = "can";
  g.instruction = "put the can on the plate";
  g.chooser = "oracle_label";
  g.seed = 9007199254740991ULL;  // 2^53 - 1: kept exactly
  g.episode = 3;
  g.step = 7;
  g.chosen = candidates - 1;
  g.frame_index = 57;
  g.episode_length = 121;
  for (int c = 0; c < candidates; ++c) {
    g.labels.push_back(0.1f * static_cast<float>(c));
    g.distances.push_back(0.3f - 0.01f * static_cast<float>(c));
    g.scores.push_back(0.05f * static_cast<float>(c));
    // The object in view of both cameras, the container behind the wrist camera.
    g.object_regions.push_back({{1.5f + c, 2.25f, 0.75f}, {4.0f, 5.0f + c, 2.5f}});
    g.container_regions.push_back({{6.0f, 7.0f, 1.0f + c}, ImageRegion{}});
    auto& frames = g.frames.emplace_back();
    for (int f = 0; f < shape().frames_per_candidate(); ++f) {
      Image im;
      im.width = im.height = 8;
      im.pixels.resize(8 * 8 * 3);
      for (size_t i = 0; i < im.pixels.size(); ++i) im.pixels[i] = static_cast<std::uint8_t>(base + c * 16 + f * 3 + i);
      frames.push_back(std::move(im));
    }
  }
  return g;
}

std::string path(const std::string& name) { return ::testing::TempDir() + "candidate_groups_" + name; }

TEST(CandidateGroups, WhatIsWrittenReadsBackExactly) {
  {
    CandidateGroupWriter w(path("a.h5"), shape(), "a test");
    w.write(group(3, 0));
    w.write(group(2, 100));
    EXPECT_EQ(w.groups(), 2);
  }
  const CandidateGroupReader r(path("a.h5"));
  EXPECT_EQ(r.shape(), shape());
  EXPECT_EQ(r.source(), "a test");
  ASSERT_EQ(r.groups().size(), 2u);
  const CandidateGroup want = group(3, 0);
  const CandidateGroup& got = r.groups()[0];
  EXPECT_EQ(got.task, want.task);
  EXPECT_EQ(got.instruction, want.instruction);
  EXPECT_EQ(got.chooser, want.chooser);
  EXPECT_EQ(got.seed, want.seed);
  EXPECT_EQ(got.episode, 3);
  EXPECT_EQ(got.step, 7);
  EXPECT_EQ(got.chosen, 2);
  EXPECT_EQ(got.frame_index, 57);
  EXPECT_EQ(got.episode_length, 121);
  EXPECT_EQ(got.labels, want.labels);
  EXPECT_EQ(got.distances, want.distances);
  EXPECT_EQ(got.scores, want.scores);
  ASSERT_EQ(got.object_regions.size(), 3u);
  ASSERT_EQ(got.container_regions.size(), 3u);
  for (size_t c = 0; c < 3; ++c)
    for (size_t v = 0; v < 2; ++v) {
      const ImageRegion &o = got.object_regions[c][v], &w = want.object_regions[c][v];
      EXPECT_TRUE(o.x == w.x && o.y == w.y && o.radius == w.radius) << c << " " << v;
      EXPECT_EQ(got.container_regions[c][v].known(), v == 0);
    }
  for (size_t c = 0; c < 3; ++c) EXPECT_EQ(got.container_regions[c][0].radius, 1.0f + static_cast<float>(c));
  const auto frames = r.frames(0);
  ASSERT_EQ(frames.size(), 3u);
  for (size_t c = 0; c < 3; ++c)
    for (size_t f = 0; f < 4; ++f) EXPECT_EQ(frames[c][f].pixels, want.frames[c][f].pixels) << c << " " << f;
  EXPECT_EQ(r.frames(1).size(), 2u);
}

TEST(CandidateGroups, AGroupThatDoesNotFitTheShapeIsRefusedAndTheOthersKept) {
  {
    CandidateGroupWriter w(path("b.h5"), shape(), "a test");
    w.write(group(2, 0));
    CandidateGroup small = group(2, 0);
    small.frames[1].pop_back();
    try {
      w.write(small);
      ADD_FAILURE() << "a candidate with 3 frames was written to a file of 4";
    } catch (const RunError& e) {
      EXPECT_NE(std::string(e.what()).find("a candidate has 3 frames, the shape (cameras exterior+wrist, history 1, "
                                           "stride 0.2 s, 8 px) 4"),
                std::string::npos)
          << e.what();
    }
    CandidateGroup unlabelled = group(2, 0);
    unlabelled.labels.pop_back();
    EXPECT_THROW(w.write(unlabelled), RunError);
    CandidateGroup one_camera = group(2, 0);
    one_camera.container_regions[1].pop_back();
    try {
      w.write(one_camera);
      ADD_FAILURE() << "regions of one camera were written to a file of two";
    } catch (const RunError& e) {
      EXPECT_NE(std::string(e.what()).find("container regions of 1 cameras, not 2"), std::string::npos) << e.what();
    }
    CandidateGroup unplaced = group(2, 0);  // a recording without regions: none written, none read
    unplaced.object_regions.clear();
    unplaced.container_regions.clear();
    w.write(unplaced);
  }
  const CandidateGroupReader r(path("b.h5"));
  ASSERT_EQ(r.groups().size(), 2u);
  EXPECT_EQ(r.groups()[0].object_regions.size(), 2u);
  EXPECT_TRUE(r.groups()[1].object_regions.empty() && r.groups()[1].container_regions.empty());
}

TEST(CandidateGroups, DamagedAndForeignFilesAreErrorsNamingThem) {
  {
    CandidateGroupWriter w(path("c.h5"), shape(), "a test");
    for (int k = 0; k < 4; ++k) w.write(group(4, static_cast<std::uint8_t>(k)));
  }
  const auto size = fs::file_size(path("c.h5"));
  fs::copy_file(path("c.h5"), path("truncated.h5"), fs::copy_options::overwrite_existing);
  fs::resize_file(path("truncated.h5"), size / 2);
  try {
    const CandidateGroupReader r(path("truncated.h5"));
    for (size_t k = 0; k < r.groups().size(); ++k) (void)r.frames(k);
    ADD_FAILURE() << "half a file read as whole";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path("truncated.h5")), std::string::npos) << e.what();
  }
  std::ofstream(path("text.h5")) << "not hdf5";
  try {
    const CandidateGroupReader r(path("text.h5"));
    ADD_FAILURE() << "a text file read as candidate groups";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'" + path("text.h5") + "' is not a candidate-group file"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace densereward

namespace densereward {
namespace {

TEST(CandidateGroups, AMissingFileIsNamed) {
  try {
    const CandidateGroupReader r(path("missing.h5"));
    ADD_FAILURE() << "a missing file read";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path("missing.h5") + "': no such candidate-group file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace densereward
