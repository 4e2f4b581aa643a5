// The refusal of a test set that shares a scene (an episode seed) with its training set.
#include <gtest/gtest.h>

#include "core/common/errors.h"
#include "core/dataset/scene_overlap.h"

namespace densereward {
namespace {

std::string error_of(const SceneSet& train, const SceneSet& test) {
  try {
    refuse_shared_scenes(train, test);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(SceneOverlap, DisjointSetsPass) {
  EXPECT_EQ(error_of({"a (training set)", {1, 2, 3}, {}}, {"b (test set)", {4, 5}, {}}), "");
  EXPECT_EQ(error_of({"a (training set)", {}, {}}, {"b (test set)", {4}, {}}), "");
}

TEST(SceneOverlap, ASharedSeedNamesBothSetsTheSeedAndItsEpisodes) {
  const std::string e = error_of({"data/train (training set)", {10, 11, 12}, {"demo_0", "demo_1", "demo_2"}},
                                 {"data/test (test set)", {7, 12, 11}, {"demo_0", "demo_1", "demo_2"}});
  EXPECT_NE(e.find("data/test (test set) shares 2 scenes with data/train (training set)"), std::string::npos) << e;
  EXPECT_NE(e.find("seed 12 is in both (demo_1 there) (demo_2 there)"), std::string::npos) << e;
}

}  // namespace
}  // namespace densereward
