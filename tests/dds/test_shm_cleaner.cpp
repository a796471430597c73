// Stale Fast DDS shared-memory files are removed, files a live process holds are kept, and files
// that are not Fast DDS's are never touched.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "daemon/dds/shm_cleaner.hpp"

namespace afsd::dds {
namespace {

namespace fs = std::filesystem;

class ShmDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("afsd-shm-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void touch(const std::string& name) { std::ofstream(dir_ / name) << "x"; }
  bool exists(const std::string& name) const { return fs::exists(dir_ / name); }

  fs::path dir_;
};

TEST_F(ShmDir, RemovesUnlockedSegmentsAndPorts) {
  touch("fastrtps_0123456789abcdef");
  touch("fastrtps_0123456789abcdef_el");
  touch("fastrtps_port7411");
  touch("fastrtps_port7411_sl");  // the other lock suffix Fast DDS uses
  touch("sem.fastrtps_port7411_mutex");
  const ShmCleanResult r = clean_stale_shm_files(dir_);
  EXPECT_EQ(r.stale_segments_removed, 1);
  EXPECT_EQ(r.stale_ports_removed, 1);
  EXPECT_EQ(r.in_use, 0);
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(ShmDir, KeepsFilesWhoseLockIsHeld) {
  touch("fastrtps_fedcba9876543210");
  touch("fastrtps_fedcba9876543210_el");
  // Held through its own open file description, as a live participant in another process holds it.
  const int fd = ::open((dir_ / "fastrtps_fedcba9876543210_el").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  const ShmCleanResult r = clean_stale_shm_files(dir_);
  ::close(fd);
  EXPECT_EQ(r.stale_segments_removed, 0);
  EXPECT_EQ(r.in_use, 1);
  EXPECT_TRUE(exists("fastrtps_fedcba9876543210"));
  EXPECT_TRUE(exists("fastrtps_fedcba9876543210_el"));
}

TEST_F(ShmDir, LeavesOtherFilesAlone) {
  touch("fastrtps_short_el");  // not 16 characters: not a segment lock
  touch("postgres_shm_el");
  touch("fastrtps_port123456_el");        // six digits: not a port
  touch("fastrtps_0123456789ABCDEF_el");  // upper case: not Fast DDS's naming
  touch("fastrtps_0123456789abcdef");     // a segment without a lock file is not judged
  const ShmCleanResult r = clean_stale_shm_files(dir_);
  EXPECT_EQ(r.stale_segments_removed + r.stale_ports_removed + r.in_use, 0);
  EXPECT_TRUE(exists("fastrtps_short_el"));
  EXPECT_TRUE(exists("postgres_shm_el"));
  EXPECT_TRUE(exists("fastrtps_port123456_el"));
  EXPECT_TRUE(exists("fastrtps_0123456789ABCDEF_el"));
  EXPECT_TRUE(exists("fastrtps_0123456789abcdef"));
}

TEST_F(ShmDir, MissingDirectoryCleansNothing) {
  const ShmCleanResult r = clean_stale_shm_files(dir_ / "absent");
  EXPECT_EQ(r.stale_segments_removed + r.stale_ports_removed + r.in_use, 0);
}

}  // namespace
}  // namespace afsd::dds
