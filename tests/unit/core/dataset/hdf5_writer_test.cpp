// The episode writer on a full disk: libhdf5 1.10, writing a file itself, crashed closing it once
// a write had failed (exit 139 in `generate` on a full filesystem). The writer builds the file in
// memory and writes it with POSIX calls, so a full disk (/dev/full here) is a RunError naming the
// file, and the same episode written where there is room reads back.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"
#include "core/dataset/hdf5_writer.h"
#include "unit/support/synthetic_episode.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

TEST(Hdf5ShardWriter, AFullDiskIsAWriteErrorNamingTheFile) {
  ASSERT_TRUE(fs::exists("/dev/full"));
  const EpisodeResult episode = testing::synthetic_episode("success", {0.0, 0.4, 1.0});
  Hdf5ShardWriter full("/dev/full", "{}");
  full.write(0, episode, "d");
  try {
    full.close();
    ADD_FAILURE() << "writing to /dev/full succeeded";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot write '/dev/full': No space left on device"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(fs::exists("/dev/full")) << "the failed write removed what it wrote to, a device";

  const std::string dir = ::testing::TempDir() + "writer_room";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Hdf5ShardWriter ok(dir + "/data_000.hdf5", "{}");
  ok.write(0, episode, "d");
  ok.close();
  const DatasetReader back(dir);
  ASSERT_EQ(back.episodes().size(), 1u);
  EXPECT_EQ(back.episodes()[0].rewards.size(), 3u);
}

}  // namespace
}  // namespace densereward
