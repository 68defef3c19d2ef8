#include "map/team_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "synthetic_maps.h"

namespace cmap::map {
namespace {

using testing::GroundPatch;
using testing::InFrame;
using testing::MakeChunk;
using testing::PoseXyzYaw;

double Terrain(double x, double y) { return 0.3 * std::sin(0.2 * x) + 0.1 * y; }

// Four keyframes 8 m apart along x, each seeing the ground 6 m around it.
std::vector<Pose3> TruePoses() {
  std::vector<Pose3> poses;
  for (int k = 0; k < 4; ++k) poses.push_back(PoseXyzYaw(8.0 * k, 0.0, 1.0, 0.1 * k));
  return poses;
}

std::vector<MapChunk> Chunks() {
  std::vector<MapChunk> chunks;
  const std::vector<Pose3> poses = TruePoses();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Matrix3Xf ground = GroundPatch(8.0 * k, 0.0, 6.0, 0.05, Terrain);
    chunks.push_back(MakeChunk(1, k, InFrame(poses[k], ground)));
  }
  return chunks;
}

// The true poses, and the same moved by `dz` in height each keyframe further.
PoseSet Set(const std::string& name, double dz_per_keyframe) {
  PoseSet set{name, {}};
  const std::vector<Pose3> poses = TruePoses();
  for (int k = 0; k < 4; ++k) {
    Pose3 T = poses[k];
    T.translation.z() += dz_per_keyframe * k;
    set.T_world_keyframe[MakeKey(1, k)] = T;
  }
  return set;
}

ElevationGrid TrueGrid() {
  ElevationGrid truth;
  truth.cell_size_m = 0.2;
  truth.x_min_m = -6.0;
  truth.y_min_m = -6.0;
  truth.height_m.resize(180, 60);
  for (int ix = 0; ix < 180; ++ix)
    for (int iy = 0; iy < 60; ++iy) {
      const Eigen::Vector2d c = truth.CellCentre(ix, iy);
      truth.height_m(ix, iy) = float(Terrain(c.x(), c.y()));
    }
  truth.variance_m2.setZero(180, 60);
  truth.count.setZero(180, 60);
  return truth;
}

TEST(BuildTeamMaps, PlacesTheSameChunksAtEachPoseSetAndScoresThemOnCommonCells) {
  const std::vector<PoseSet> sets = {Set("truth", 0.0), Set("drifted", 0.1)};
  auto maps = BuildTeamMaps(Chunks(), sets, {});
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  ASSERT_EQ(maps->maps.size(), 2u);
  EXPECT_EQ(maps->chunks, 4);
  EXPECT_EQ(maps->chunk_bytes, maps->chunk_points * 12);
  EXPECT_EQ(maps->maps[0].name, "truth");
  EXPECT_GT(maps->maps[1].replace_seconds, 0.0);
  EXPECT_GT(maps->maps[0].cloud.size(), 1000);
  const ElevationGrid truth = TrueGrid();
  auto scores = ScoreTeamMaps(maps->maps, MapTruth{&truth, std::nullopt}, {});
  ASSERT_TRUE(scores.ok()) << scores.status().ToString();
  ASSERT_TRUE(scores->maps[0].elevation && scores->maps[1].elevation);
  const ElevationComparison& right = *scores->maps[0].elevation;
  const ElevationComparison& drifted = *scores->maps[1].elevation;
  EXPECT_EQ(right.cells_compared, drifted.cells_compared);
  EXPECT_LT(right.rmse_m, 0.02);
  // Heights off by 0, 0.1, 0.2, 0.3 m over (overlapping) quarters: about 0.19 m.
  EXPECT_GT(drifted.rmse_m, 0.12);
  EXPECT_LT(drifted.rmse_m, 0.3);
  EXPECT_FALSE(scores->maps[0].box_fit.has_value());  // no true box given
}

TEST(BuildTeamMaps, FitsTheBoxInEachMap) {
  std::vector<MapChunk> chunks = Chunks();
  // A 1 m cube on the ground at (8, 2): its walls and top, seen by keyframe 1.
  const Box box{Eigen::Vector3d(8.0, 2.0, Terrain(8.0, 2.0) + 0.5), 0.3, Eigen::Vector3d::Ones()};
  std::vector<Eigen::Vector3f> points;
  for (double u = -0.5; u <= 0.5; u += 0.04)
    for (double v = -0.5; v <= 0.5; v += 0.04) {
      const Eigen::Vector3d faces[] = {
          {u, v, 0.5}, {0.5, u, v}, {-0.5, u, v}, {u, 0.5, v}, {u, -0.5, v}};
      for (const Eigen::Vector3d& f : faces)
        points.push_back(
            (box.centre_in_world + Eigen::AngleAxisd(box.yaw_rad, Eigen::Vector3d::UnitZ()) * f)
                .cast<float>());
    }
  Eigen::Matrix3Xf in_world(3, Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) in_world.col(Eigen::Index(i)) = points[i];
  chunks.push_back(MakeChunk(1, 4, InFrame(TruePoses()[1], in_world)));
  std::vector<PoseSet> sets = {Set("truth", 0.0)};
  sets[0].T_world_keyframe[MakeKey(1, 4)] = TruePoses()[1];
  auto maps = BuildTeamMaps(std::move(chunks), sets, {});
  ASSERT_TRUE(maps.ok()) << maps.status().ToString();
  auto scores = ScoreTeamMaps(maps->maps, MapTruth{nullptr, box}, {});
  ASSERT_TRUE(scores.ok());
  ASSERT_TRUE(scores->maps[0].box_error.has_value()) << scores->maps[0].box_failure;
  EXPECT_LT(scores->maps[0].box_error->max_abs_size_error_m, 0.1);
  EXPECT_FALSE(scores->maps[0].elevation.has_value());  // no true elevation given
}

TEST(BuildTeamMaps, RefusesAChunkWithoutAPoseAndEmptyInputs) {
  PoseSet partial = Set("partial", 0.0);
  partial.T_world_keyframe.erase(MakeKey(1, 2));
  const std::vector<PoseSet> sets = {Set("truth", 0.0), partial};
  auto maps = BuildTeamMaps(Chunks(), sets, {});
  ASSERT_FALSE(maps.ok());
  EXPECT_EQ(maps.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(maps.status().message().find("partial"), std::string::npos);
  EXPECT_FALSE(BuildTeamMaps({}, sets, {}).ok());
  EXPECT_FALSE(BuildTeamMaps(Chunks(), {}, {}).ok());
}

}  // namespace
}  // namespace cmap::map
