#include "io/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("cmap_dataset_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ScanCloud RandomCloud(int n, bool rgb, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-50.f, 50.f);
  ScanCloud c;
  c.xyz.resize(3, n);
  for (int i = 0; i < n; ++i) c.xyz.col(i) << u(rng), u(rng), u(rng);
  if (rgb) {
    c.rgb.resize(3, n);
    for (int i = 0; i < n; ++i) c.rgb.col(i) << uint8_t(rng()), uint8_t(rng()), uint8_t(rng());
  }
  return c;
}

RobotDataset MakeRobot(const std::string& name, int id, SensorKind kind, int scans) {
  RobotDataset r;
  r.name = name;
  r.id = id;
  r.platform = "test rover";
  r.odom_frame = name + "/odom";
  r.body_frame = name + "/base_link";
  r.sensor.kind = kind;
  r.sensor.frame = name + "/sensor";
  r.sensor.rate_hz = 10.0;
  r.sensor.T_body_sensor =
      Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())), {0.2, 0, 1.1});
  r.sensor.lidar.num_beams = 32;
  r.sensor.stereo.fx_px = 123.5;
  r.T_world_odom =
      Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ())), {10, -5, 2});
  for (int i = 0; i < scans; ++i) {
    const Pose3 p(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ())),
                  Eigen::Vector3d(i, 0.5 * i, 0.01 * i));
    r.groundtruth.push_back({0.1 * i, *r.T_world_odom * p});
    r.odometry.push_back({0.1 * i, p});
    r.scan_paths.push_back("");
    r.scan_stamps.push_back(0.1 * i);
  }
  RobotDetection d;
  d.stamp_s = 0.1;
  d.observer = name;
  d.target = "other";
  d.T_observer_target = Pose3(Eigen::Quaterniond(0.9, 0.1, -0.2, 0.3).normalized(), {3, 4, -0.5});
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) d.covariance(a, b) = a == b ? 0.01 * (a + 1) : 0.001 * (a + b);
  r.detections.push_back(d);
  return r;
}

// Writes a two-robot dataset with a lidar and a stereo robot and their scans.
Dataset WriteSample(const fs::path& dir) {
  Dataset d;
  d.name = "sample";
  d.scenario = "configs/scenarios/none.yaml";
  d.seed = 42;
  d.robots = {MakeRobot("reu1", 1, SensorKind::kLidar, 3),
              MakeRobot("reu3", 3, SensorKind::kStereo, 2)};
  EXPECT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  for (auto& r : d.robots) {
    for (size_t i = 0; i < r.scan_paths.size(); ++i) {
      r.scan_paths[i] = ScanPath((dir / r.name).string(), static_cast<int>(i));
      const auto cloud = RandomCloud(100 + i, r.sensor.kind == SensorKind::kStereo, i);
      EXPECT_TRUE(WriteScan(r.scan_paths[i], cloud).ok());
    }
  }
  return d;
}

void ExpectPoseNear(const Pose3& a, const Pose3& b) {
  EXPECT_LT(TranslationDistance(a, b), 1e-7)
      << a.translation.transpose() << " vs " << b.translation.transpose();
  EXPECT_LT(RotationAngle(a, b), 1e-7);
}

TEST(Dataset, RoundTripsThroughItsReader) {
  const fs::path dir = FreshDir("roundtrip");
  const Dataset written = WriteSample(dir);
  auto read = ReadDataset(dir.string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->name, "sample");
  EXPECT_EQ(read->seed, 42u);
  ASSERT_EQ(read->robots.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const RobotDataset& w = written.robots[k];
    const RobotDataset& r = read->robots[k];
    EXPECT_EQ(r.name, w.name);
    EXPECT_EQ(r.id, w.id);
    EXPECT_EQ(r.sensor.kind, w.sensor.kind);
    EXPECT_EQ(r.sensor.frame, w.sensor.frame);
    EXPECT_EQ(r.sensor.lidar.num_beams, w.sensor.kind == SensorKind::kLidar ? 32 : 16);
    EXPECT_DOUBLE_EQ(r.sensor.stereo.fx_px, w.sensor.kind == SensorKind::kStereo ? 123.5 : 95.0);
    ExpectPoseNear(r.sensor.T_body_sensor, w.sensor.T_body_sensor);
    ASSERT_TRUE(r.T_world_odom.has_value());
    ExpectPoseNear(*r.T_world_odom, *w.T_world_odom);
    EXPECT_EQ(r.scan_stamps, w.scan_stamps);
    ASSERT_EQ(r.odometry.size(), w.odometry.size());
    ExpectPoseNear(r.odometry.back().T_world_body, w.odometry.back().T_world_body);
    ExpectPoseNear(r.groundtruth.back().T_world_body, w.groundtruth.back().T_world_body);
    ASSERT_EQ(r.scan_paths, w.scan_paths);
    ASSERT_EQ(r.detections.size(), 1u);
    EXPECT_EQ(r.detections[0].target, "other");
    ExpectPoseNear(r.detections[0].T_observer_target, w.detections[0].T_observer_target);
    EXPECT_LT((r.detections[0].covariance - w.detections[0].covariance).norm(), 1e-9);
  }
}

TEST(Dataset, ReferenceBoxAndTerrainRoundTripAndAreOptional) {
  const fs::path dir = FreshDir("reference_box");
  Dataset d = WriteSample(dir);
  auto plain = ReadDataset(dir.string());
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_FALSE(plain->reference_box.has_value());  // a real recording has none
  EXPECT_TRUE(plain->groundtruth_elevation.empty());
  d.reference_box = ReferenceBox{{6.0, 4.0, 0.37}, {1.0, 0.8, 0.6}, 0.52};
  d.groundtruth_elevation = "groundtruth_elevation.tif";
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  auto missing = ReadDataset(dir.string());  // named, but the file is not there
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("groundtruth_elevation.tif"), std::string::npos)
      << missing.status().message();
  std::ofstream(dir / "groundtruth_elevation.tif") << "stand-in";
  auto read = ReadDataset(dir.string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_TRUE(read->reference_box.has_value());
  EXPECT_LT((read->reference_box->center_m - Eigen::Vector3d(6.0, 4.0, 0.37)).norm(), 1e-9);
  EXPECT_LT((read->reference_box->size_m - Eigen::Vector3d(1.0, 0.8, 0.6)).norm(), 1e-9);
  EXPECT_NEAR(read->reference_box->yaw_rad, 0.52, 1e-9);
  EXPECT_EQ(read->groundtruth_elevation, "groundtruth_elevation.tif");
}

TEST(Dataset, ScansRoundTripBitExact) {
  const fs::path dir = FreshDir("scans");
  for (bool rgb : {false, true}) {
    const auto cloud = RandomCloud(1000, rgb, 7);
    const std::string path = (dir / (rgb ? "c.pcd" : "p.pcd")).string();
    ASSERT_TRUE(WriteScan(path, cloud).ok());
    auto back = ReadScan(path);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    EXPECT_EQ(back->xyz, cloud.xyz);
    EXPECT_EQ(back->rgb, cloud.rgb);
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const size_t data = bytes.find("DATA binary\n") + 12;
    EXPECT_EQ(bytes.size(), data + 1000 * (rgb ? 16 : 12));  // packed, no padding
  }
  auto empty = ReadScan((dir / "e.pcd").string());
  EXPECT_EQ(empty.status().code(), StatusCode::kNotFound);
  ASSERT_TRUE(WriteScan((dir / "e.pcd").string(), ScanCloud{}).ok());
  EXPECT_EQ(ReadScan((dir / "e.pcd").string())->xyz.cols(), 0);
}

// Files written by PCL itself: ascii with normals, binary with extra fields and U rgb.
TEST(Dataset, ReadsPcdFilesWrittenByPcl) {
  const fs::path data = testing::SharedData("pointclouds_pcl/test");
  // Missing data is a failure, not a skip: a skipped test would pass the suite unread.
  ASSERT_TRUE(fs::exists(data / "bun0.pcd"))
      << "shared data missing: expected " << (data / "bun0.pcd")
      << " (lay shared/data beside the checkout, or set CMAP_SHARED_DATA)";
  auto ascii = ReadScan((data / "bun0.pcd").string());
  ASSERT_TRUE(ascii.ok()) << ascii.status().ToString();
  EXPECT_EQ(ascii->xyz.cols(), 397);
  EXPECT_NEAR(ascii->xyz(0, 0), 0.0054215998f, 1e-9f);
  EXPECT_NEAR(ascii->xyz(2, 0), 0.040748999f, 1e-9f);
  auto colored = ReadScan((data / "colored_cloud.pcd").string());
  ASSERT_TRUE(colored.ok()) << colored.status().ToString();
  EXPECT_EQ(colored->xyz.cols(), 1000);
  EXPECT_TRUE(colored->has_rgb());
  EXPECT_GT(colored->rgb.cast<int>().sum(), 0);
  EXPECT_LT(colored->xyz.cwiseAbs().maxCoeff(), 1e3f);  // offsets right: no garbage floats
  auto compressed = ReadScan((data / "milk_color.pcd").string());
  ASSERT_FALSE(compressed.ok());
  EXPECT_NE(compressed.status().message().find("binary_compressed"), std::string::npos);
}

void Replace(const fs::path& file, const std::string& from, const std::string& to) {
  std::ifstream in(file);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << file;
  text.replace(at, from.size(), to);
  std::ofstream(file) << text;
}

void ExpectErrorMentions(const fs::path& dir, const std::vector<std::string>& words) {
  auto read = ReadDataset(dir.string());
  ASSERT_FALSE(read.ok());
  for (const auto& w : words)
    EXPECT_NE(read.status().message().find(w), std::string::npos) << read.status().message();
}

TEST(Dataset, MalformedDatasetYamlNamesTheFile) {
  const fs::path dir = FreshDir("malformed");
  WriteSample(dir);
  const std::string yaml = (dir / "dataset.yaml").string();
  Replace(dir / "dataset.yaml", "world_frame:", "wrold_frame:");
  ExpectErrorMentions(dir, {yaml, "wrold_frame"});
  Replace(dir / "dataset.yaml", "wrold_frame:", "world_frame:");
  Replace(dir / "dataset.yaml", "rate_hz: 10", "rate_hz: fast");
  ExpectErrorMentions(dir, {yaml, "robots[0].sensor.rate_hz"});
  Replace(dir / "dataset.yaml", "rate_hz: fast", "rate_hz: [10");
  ExpectErrorMentions(dir, {yaml, "malformed YAML"});
  fs::remove(dir / "dataset.yaml");
  ExpectErrorMentions(dir, {yaml});
}

TEST(Dataset, InconsistentRobotFilesAreErrors) {
  const fs::path dir = FreshDir("inconsistent");
  WriteSample(dir);
  Replace(dir / "reu1" / "calib.yaml", "num_beams", "num_beam");
  ExpectErrorMentions(dir, {(dir / "reu1" / "calib.yaml").string(), "num_beam"});
  Replace(dir / "reu1" / "calib.yaml", "num_beam", "num_beams");
  Replace(dir / "dataset.yaml", "num_scans: 3", "num_scans: 4");
  ExpectErrorMentions(dir, {"num_scans 4", "reu1"});
  Replace(dir / "dataset.yaml", "num_scans: 4", "num_scans: 3");
  std::ofstream(dir / "reu3" / "detections.csv", std::ios::app) << "1.0,reu1,1,2\n";
  ExpectErrorMentions(dir, {(dir / "reu3" / "detections.csv").string() + ":3"});
}

TEST(Dataset, MissingScanNamesTheFile) {
  const fs::path dir = FreshDir("missing_scan");
  WriteSample(dir);
  const fs::path scan = dir / "reu3" / "scans" / "000001.pcd";
  ASSERT_TRUE(fs::remove(scan));
  auto read = ReadDataset(dir.string());
  ASSERT_FALSE(read.ok());
  EXPECT_EQ(read.status().code(), StatusCode::kNotFound);
  EXPECT_NE(read.status().message().find(scan.string()), std::string::npos)
      << read.status().message();
}

TEST(Dataset, ABoxWithANegativeSideNamesTheKey) {
  const fs::path dir = FreshDir("bad_box");
  Dataset d = WriteSample(dir);
  d.reference_box = ReferenceBox{{6.0, 4.0, 0.5}, {1.0, 1.0, 1.0}, 0.0};
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  Replace(dir / "dataset.yaml", "size_m: [1, 1, 1]", "size_m: [1, -1, 1]");
  ExpectErrorMentions(dir, {"reference_box.size_m", "positive"});
}

TEST(Dataset, ARobotIdOutsideTheKeyRangeNamesTheKey) {
  const fs::path dir = FreshDir("bad_id");
  WriteSample(dir);  // before issue 18 id 52 reached MakeKey's assert (compiled out in release)
  Replace(dir / "dataset.yaml", "id: 1", "id: 52");
  ExpectErrorMentions(dir, {(dir / "dataset.yaml").string(), "robots[0].id", "52"});
  Replace(dir / "dataset.yaml", "id: 52", "id: -1");
  ExpectErrorMentions(dir, {"robots[0].id", "-1"});
  Replace(dir / "dataset.yaml", "id: -1", "id: 51");
  EXPECT_TRUE(ReadDataset(dir.string()).ok());
}

TEST(Dataset, ASingularDetectionCovarianceNamesTheLine) {
  const fs::path dir = FreshDir("singular_detection");
  Dataset d = WriteSample(dir);
  Matrix6d psd = Matrix6d::Zero();  // x and y perfectly correlated: positive semi-definite
  psd.diagonal() << 0.01, 0.01, 0.02, 0.001, 0.001, 0.001;
  psd(0, 1) = psd(1, 0) = 0.01;
  d.robots[1].detections[0].covariance = psd;
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  ExpectErrorMentions(dir, {(dir / "reu3" / "detections.csv").string() + ":2", "covariance"});
  psd(0, 1) = psd(1, 0) = 0.0;
  psd(5, 5) = 0.0;  // a zero variance
  d.robots[1].detections[0].covariance = psd;
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  ExpectErrorMentions(dir, {(dir / "reu3" / "detections.csv").string() + ":2", "covariance"});
}


TEST(Dataset, AHugeScanCountIsAnErrorNotAnAllocation) {
  const fs::path dir = FreshDir("huge_num_scans");
  WriteSample(dir);  // before, num_scans sized a vector of paths first: 2e9 of them threw bad_alloc
  Replace(dir / "dataset.yaml", "num_scans: 3", "num_scans: 2000000000");
  ExpectErrorMentions(dir, {"num_scans 2000000000", "scan_stamps.txt (3)"});
}

TEST(Dataset, ARobotNamedDotDotIsRefused) {
  const fs::path dir = FreshDir("dot_dot");
  WriteSample(dir);
  Replace(dir / "dataset.yaml", "name: reu1", "name: ..");
  ExpectErrorMentions(dir, {"robots[0].name", "directory name"});
}

}  // namespace
}  // namespace cmap
