#include "matching/options_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_paths.h"

namespace cmap::matching {
namespace {

TEST(OptionsYaml, ShippedDefaultFileEqualsTheDefaults) {
  const std::string path = (testing::SourceDir() / "configs/matching/default.yaml").string();
  const StatusOr<MatchingOptions> loaded = LoadMatchingOptions(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(MatchingOptionsToYaml(*loaded), MatchingOptionsToYaml(MatchingOptions{}));
}

TEST(OptionsYaml, EveryShippedMatchingConfigLoads) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::SourceDir() / "configs/matching")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    const StatusOr<MatchingOptions> loaded = LoadMatchingOptions(entry.path().string());
    EXPECT_TRUE(loaded.ok()) << entry.path() << ": " << loaded.status().ToString();
  }
  EXPECT_GE(files, 1);
}

TEST(OptionsYaml, RoundTripsEveryField) {
  MatchingOptions changed;
  changed.keypoints.detector = KeypointDetector::kIss3d;
  changed.correspondences.mutual_check = false;
  changed.icp.max_iterations = 7;
  changed.random_seed = 123456789012345ull;
  changed.preprocess.voxel_size_m = 0.125;
  const StatusOr<MatchingOptions> parsed = ParseMatchingOptions(MatchingOptionsToYaml(changed));
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_EQ(MatchingOptionsToYaml(*parsed), MatchingOptionsToYaml(changed));
  EXPECT_EQ(parsed->keypoints.detector, KeypointDetector::kIss3d);
  EXPECT_EQ(parsed->random_seed, 123456789012345ull);
}

TEST(OptionsYaml, PartialFileKeepsOtherDefaults) {
  const StatusOr<MatchingOptions> parsed =
      ParseMatchingOptions("preprocess:\n  voxel_size_m: 0.4\n");
  ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
  EXPECT_DOUBLE_EQ(parsed->preprocess.voxel_size_m, 0.4);
  EXPECT_DOUBLE_EQ(parsed->icp.cauchy_scale_m, MatchingOptions{}.icp.cauchy_scale_m);
  EXPECT_TRUE(ParseMatchingOptions("").ok());
}

TEST(OptionsYaml, UnknownKeyIsAnErrorNamingIt) {
  const StatusOr<MatchingOptions> parsed =
      ParseMatchingOptions("icp:\n  max_iteration: 5\n", "test.yaml");
  ASSERT_FALSE(parsed.ok());
  EXPECT_EQ(parsed.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(parsed.status().message().find("test.yaml: icp.max_iteration: unknown key"),
            std::string::npos)
      << parsed.status().message();
}

TEST(OptionsYaml, UnknownSectionIsAnError) {
  const StatusOr<MatchingOptions> parsed = ParseMatchingOptions("filters:\n  a: 1\n");
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("filters: unknown section"), std::string::npos)
      << parsed.status().message();
}

TEST(OptionsYaml, WrongTypesAndBadValuesAreErrors) {
  EXPECT_FALSE(ParseMatchingOptions("icp:\n  max_iterations: lots\n").ok());
  EXPECT_FALSE(ParseMatchingOptions("keypoints:\n  detector: sift\n").ok());
  EXPECT_FALSE(ParseMatchingOptions("icp: 3\n").ok());
  EXPECT_FALSE(ParseMatchingOptions("[1, 2]").ok());
  EXPECT_FALSE(ParseMatchingOptions("preprocess: {voxel_size_m: [1\n").ok());  // syntax
  const StatusOr<MatchingOptions> invalid =
      ParseMatchingOptions("preprocess:\n  voxel_size_m: 0\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("preprocess.voxel_size_m must be > 0"),
            std::string::npos)
      << invalid.status().message();
}

TEST(OptionsYaml, MissingFileIsNotFound) {
  EXPECT_EQ(LoadMatchingOptions("/nonexistent/matching.yaml").status().code(),
            StatusCode::kNotFound);
}

}  // namespace
}  // namespace cmap::matching
