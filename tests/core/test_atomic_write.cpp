// SPDX-License-Identifier: GPL-3.0-or-later
// The output set is all or nothing (docs/architecture.md, "Output"): a failure at any step leaves
// the target directory as it was, and two sets committed into one directory never interleave.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/memory.h"

namespace fs = std::filesystem;
using namespace serpentine;

namespace {

class Output : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("serpentine_output_" + std::to_string(::getpid()) + "_" +
                                        testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Every file under the directory with its bytes (directories as "<dir>").
  std::map<std::string, std::string> listing() const {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir_)) {
      const std::string name = fs::relative(e.path(), dir_).string();
      if (e.is_directory()) {
        out[name] = "<dir>";
      } else {
        std::ifstream in(e.path(), std::ios::binary);
        std::ostringstream bytes;
        bytes << in.rdbuf();
        out[name] = bytes.str();
      }
    }
    return out;
  }
  void put(const std::string& name, const std::string& text) const { std::ofstream(dir_ / name) << text; }

  fs::path dir_;
};

TEST_F(Output, ReplacesEarlierFilesAndLeavesNothingElse) {
  put("a.txt", "old a");
  OutputSet set;
  set.add(dir_ / "a.txt", "new a");
  set.add(dir_ / "sub" / "b.txt", "new b");
  set.commit();
  const std::map<std::string, std::string> want{{"a.txt", "new a"}, {"sub", "<dir>"}, {"sub/b.txt", "new b"}};
  EXPECT_EQ(listing(), want);
}

// A directory where a file should go (the "a directory in the way"): refused before a byte
// is written, the earlier files and the directory tree untouched.
TEST_F(Output, ADirectoryInTheWayLeavesTheTargetAsItWas) {
  put("a.txt", "old a");
  fs::create_directories(dir_ / "b.png");
  const auto before = listing();
  OutputSet set;
  set.add(dir_ / "a.txt", "new a");
  set.add(dir_ / "new" / "c.txt", "c");
  set.add(dir_ / "b.png", "b");
  EXPECT_THROW(set.commit(), IoError);
  EXPECT_EQ(listing(), before);
}

// A full disk, as a file-size limit (ulimit -f): the second file's write fails after the first was
// written; the earlier files are unchanged and no temporary or new directory is left.
TEST_F(Output, AWriteThatFailsRollsBackEverything) {
  put("a.txt", "old a");
  put("b.bin", "old b");
  const auto before = listing();
  OutputSet set;
  set.add(dir_ / "a.txt", "new a");
  set.add(dir_ / "made" / "c.txt", "c");
  set.add(dir_ / "b.bin", std::string(1 << 20, 'x'));  // beyond the limit
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  EXPECT_THROW(set.commit(), IoError);
  setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(listing(), before);
}

// Two sets into one directory at once, many times: each commit holds the directory's lock, so the
// two files always come from the same set.
TEST_F(Output, ConcurrentCommitsNeverInterleave) {
  std::vector<std::thread> writers;
  std::atomic<int> failures{0};
  for (int w = 0; w < 4; ++w)
    writers.emplace_back([&, w] {
      for (int round = 0; round < 200; ++round) {
        OutputSet set;
        const std::string tag = std::to_string(w) + ":" + std::to_string(round);
        set.add(dir_ / "first.txt", tag);
        set.add(dir_ / "second.txt", tag);
        try {
          set.commit();
        } catch (const IoError&) {
          ++failures;
        }
      }
    });
  for (auto& t : writers) t.join();
  EXPECT_EQ(failures.load(), 0);
  const auto files = listing();
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files.at("first.txt"), files.at("second.txt"));
}

TEST(Memory, RequestsBeyondTheMachineAreRefusedWithTheirNeed) {
  EXPECT_GT(memory_available(), 1u << 20);
  try {
    require_memory(1e18, "the test's grid", "test.json", "volume.voxel_size");
    FAIL() << "a request of 1e18 bytes was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "test.json");
    EXPECT_EQ(e.field(), "volume.voxel_size");
    EXPECT_NE(e.expected().find("not enough memory for the test's grid: needs 888 PiB"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(require_memory(1e6, "a small grid", "test.json", "x"));
  EXPECT_THROW(require_memory(std::nan(""), "a grid", "test.json", "x"), InputError);
}

}  // namespace
