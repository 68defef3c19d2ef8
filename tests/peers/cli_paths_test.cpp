// The tool's output directories: a command clears only what it wrote.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cmap/paths.h"

namespace cmap::cli {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr char kMarker[] = ".cmap-test-command";

// A scratch directory of this test alone, gone afterwards.
class OutputDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("cmap_cli_paths_test_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);  // the test's own scratch directory, by its unique name
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }

  static void Touch(const fs::path& path) { std::ofstream(path) << "user data\n"; }

  fs::path root_;
};

TEST_F(OutputDirTest, CreatesAMissingDirectoryAndOwnsIt) {
  auto out = PrepareOutputDir((root_ / "new" / "out").string(), kMarker);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_TRUE(out->owned);
  EXPECT_TRUE(fs::exists(root_ / "new" / "out" / kMarker));
  ASSERT_TRUE(RemoveOutputDir(*out, kMarker).ok());
  EXPECT_FALSE(fs::exists(root_ / "new" / "out"));
  EXPECT_TRUE(fs::exists(root_ / "new"));  // a parent it created is not its output
}

TEST_F(OutputDirTest, RefusesANonEmptyDirectoryWithoutTheMarkerAndKeepsItsFiles) {
  const fs::path dir = root_ / "home";
  fs::create_directories(dir);
  Touch(dir / "thesis.tex");
  auto out = PrepareOutputDir(dir.string(), kMarker);
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(out.status().message(), HasSubstr(dir.string()));
  EXPECT_THAT(out.status().message(), HasSubstr(kMarker));
  EXPECT_THAT(out.status().message(), HasSubstr("not an earlier output"));
  EXPECT_TRUE(fs::exists(dir / "thesis.tex"));
  EXPECT_FALSE(fs::exists(dir / kMarker));
}

TEST_F(OutputDirTest, ClearsAnEarlierOutputOfTheSameCommand) {
  const fs::path dir = root_ / "out";
  auto first = PrepareOutputDir(dir.string(), kMarker);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  fs::create_directories(dir / "robot" / "scans");
  Touch(dir / "robot" / "scans" / "000000.pcd");
  auto second = PrepareOutputDir(dir.string(), kMarker);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_TRUE(second->owned);
  EXPECT_FALSE(fs::exists(dir / "robot"));
  EXPECT_TRUE(fs::exists(dir / kMarker));
}

TEST_F(OutputDirTest, UsesAnEmptyDirectoryButLeavesItInPlace) {
  const fs::path dir = root_ / "empty";
  fs::create_directories(dir);
  auto out = PrepareOutputDir(dir.string(), kMarker);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_FALSE(out->owned);
  Touch(dir / "written");
  ASSERT_TRUE(RemoveOutputDir(*out, kMarker).ok());
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST_F(OutputDirTest, RefusesAFile) {
  Touch(root_ / "file");
  auto out = PrepareOutputDir((root_ / "file").string(), kMarker);
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.status().message(), HasSubstr("not a directory"));
}

TEST_F(OutputDirTest, RemovesNothingOnceTheMarkerIsGone) {
  const fs::path dir = root_ / "out";
  auto out = PrepareOutputDir(dir.string(), kMarker);
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  fs::remove(dir / kMarker);
  Touch(dir / "someone_elses");
  EXPECT_FALSE(RemoveOutputDir(*out, kMarker).ok());
  EXPECT_TRUE(fs::exists(dir / "someone_elses"));
}

TEST_F(OutputDirTest, MakesADistinctOwnedTemporaryDirectoryEachTime) {
  auto a = MakeTemporaryOutputDir("cmap_cli_paths_test_tmp_", kMarker);
  auto b = MakeTemporaryOutputDir("cmap_cli_paths_test_tmp_", kMarker);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(a->path, b->path);
  EXPECT_TRUE(a->owned);
  EXPECT_TRUE(fs::exists(fs::path(a->path) / kMarker));
  ASSERT_TRUE(RemoveOutputDir(*a, kMarker).ok());
  ASSERT_TRUE(RemoveOutputDir(*b, kMarker).ok());
  EXPECT_FALSE(fs::exists(a->path));
  EXPECT_FALSE(fs::exists(b->path));
}

}  // namespace
}  // namespace cmap::cli
