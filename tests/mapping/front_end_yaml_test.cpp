#include "mapping/front_end_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_paths.h"

namespace cmap::mapping {
namespace {

TEST(FrontEndYaml, EveryShippedConfigLoads) {
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(cmap::testing::SourceDir() / "configs/mapping")) {
    auto options = LoadFrontEndOptions(entry.path().string());
    EXPECT_TRUE(options.ok()) << entry.path() << ": " << options.status().ToString();
    ++files;
  }
  EXPECT_GE(files, 2);
}

TEST(FrontEndYaml, ReadsFieldsAndInlineMatching) {
  auto o = ParseFrontEndOptions("submap_spacing_m: 7.5\nloop_closures: false\n"
                                "matching: {correspondences: {prior_radius_m: 4}}\n");
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_EQ(o->submap_spacing_m, 7.5);
  EXPECT_FALSE(o->loop_closures);
  EXPECT_EQ(o->matching.correspondences.prior_radius_m, 4.0);
  EXPECT_EQ(o->keyframe_period_s, FrontEndOptions{}.keyframe_period_s);
}

TEST(FrontEndYaml, RoundTripsThroughItsOwnOutput) {
  FrontEndOptions given;
  given.team_gate_m = 1.25;
  given.matching.keypoints.max_keypoints = 123;
  auto back = ParseFrontEndOptions(FrontEndOptionsToYaml(given));
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->team_gate_m, 1.25);
  EXPECT_EQ(back->matching.keypoints.max_keypoints, 123);
}

TEST(FrontEndYaml, NamesTheBadKey) {
  auto unknown = ParseFrontEndOptions("submap_spacing: 5\n", "f.yaml");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.status().message().find("submap_spacing"), std::string::npos);
  EXPECT_NE(unknown.status().message().find("f.yaml"), std::string::npos);
  auto wrong_type = ParseFrontEndOptions("loop_closures: sometimes\n");
  ASSERT_FALSE(wrong_type.ok());
  EXPECT_NE(wrong_type.status().message().find("loop_closures"), std::string::npos);
  auto invalid = ParseFrontEndOptions("keyframe_period_s: -1\n");
  ASSERT_FALSE(invalid.ok());
  EXPECT_NE(invalid.status().message().find("keyframe_period_s"), std::string::npos);
}

}  // namespace
}  // namespace cmap::mapping
