// A shard whose layout claims more storage than the file holds (found by
// tests/fuzz/fuzz_hdf5_reader: a 4 GB contiguous dataset at an address past the end of a 17 KB
// file) is refused, naming the file, before a buffer of that size is made; the same shard
// undamaged reads.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/common/errors.h"
#include "core/dataset/hdf5_reader.h"

namespace densereward {
namespace {

namespace fs = std::filesystem;

// A copy of the fuzz corpus's shard (a real `generate` shard trimmed to 4 frames) in a fresh folder.
fs::path shard_copy(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("damaged_shard_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy_file(fs::path(DR_SOURCE_DIR) / "tests/fuzz/corpus/hdf5_reader/data_small.hdf5", dir / "data_000.hdf5");
  return dir;
}

TEST(DamagedShard, StorageLargerThanTheFileIsRefusedNamingIt) {
  const fs::path good = shard_copy("good");
  const DatasetReader control(good.string());
  ASSERT_FALSE(control.episodes().empty());
  EXPECT_EQ(control.episodes()[0].rewards.size(), 4u);

  // The first episode's rewards become a contiguous dataset of 2^30 floats, allocated in the file
  // at once and never written; the file is then cut before that block and its superblock's end of
  // file set there, so the file opens but the dataset's storage lies past its end.
  const fs::path dir = shard_copy("past_the_end");
  const fs::path file = dir / "data_000.hdf5";
  haddr_t offset = 0;
  hsize_t stored = 0;
  std::string group;
  {
    H5::H5File f(file.string(), H5F_ACC_RDWR);
    H5::Group data = f.openGroup("data");
    group = data.getObjnameByIdx(0);
    H5::Group demo = data.openGroup(group);
    demo.unlink("rewards");
    const hsize_t n = hsize_t(1) << 30;
    H5::DSetCreatPropList plist;
    plist.setLayout(H5D_CONTIGUOUS);
    ASSERT_GE(H5Pset_alloc_time(plist.getId(), H5D_ALLOC_TIME_EARLY), 0);
    ASSERT_GE(H5Pset_fill_time(plist.getId(), H5D_FILL_TIME_NEVER), 0);
    H5::DataSet d = demo.createDataSet("rewards", H5::PredType::NATIVE_FLOAT, H5::DataSpace(1, &n), plist);
    offset = H5Dget_offset(d.getId());
    stored = d.getStorageSize();
  }
  ASSERT_EQ(stored, hsize_t(4) << 30);
  ASSERT_EQ(static_cast<std::uintmax_t>(offset + stored), fs::file_size(file)) << "the data block is not the file's last";
  fs::resize_file(file, offset);
  {
    std::fstream io(file, std::ios::in | std::ios::out | std::ios::binary);
    char head[48];
    io.read(head, sizeof head);
    ASSERT_EQ(std::string(head, 8), "\x89HDF\r\n\x1a\n");
    ASSERT_EQ(head[8], 0) << "superblock version 0 expected (end of file at byte 40)";
    std::uint64_t eof = 0;
    std::memcpy(&eof, head + 40, 8);
    ASSERT_EQ(eof, offset + stored);
    eof = offset;
    io.seekp(40);
    io.write(reinterpret_cast<const char*>(&eof), 8);
  }
  try {
    DatasetReader reader(dir.string());
    FAIL() << "a shard whose rewards lie past its end was read";
  } catch (const RunError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'rewards' of " + group + " in '" + file.string() + "'"), std::string::npos) << what;
    EXPECT_NE(what.find("claims to store 4294967296 bytes in a file of " + std::to_string(offset)), std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace densereward
