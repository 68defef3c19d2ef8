// A minimal valid dataset (one lidar robot, two scans, one detection) written once per
// process into the fuzz scratch folder, for the targets that replace one of its files with
// the fuzz input and read the whole dataset back with ReadDataset.
#pragma once

#include <string>

#include "fuzz_support.h"
#include "io/dataset.h"

namespace cmap::fuzz {

struct DatasetFixture {
  std::filesystem::path dir;
  std::string dataset_yaml;    // the file as written, to restore after a fuzzed one
  std::string detections_csv;  // reu1/detections.csv as written
};

inline Dataset FixtureDataset() {
  Dataset d;
  d.name = "fuzz";
  d.scenario = "tests/fuzz";
  RobotDataset r;
  r.name = "reu1";
  r.id = 1;
  r.platform = "fuzz rover";
  r.odom_frame = "reu1/odom";
  r.body_frame = "reu1/base_link";
  r.sensor.frame = "reu1/lidar";
  for (int i = 0; i < 2; ++i) {
    r.odometry.push_back({0.1 * i, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0, 0))});
    r.scan_paths.push_back("");
    r.scan_stamps.push_back(0.1 * i);
  }
  RobotDetection seen;
  seen.stamp_s = 0.1;
  seen.observer = "reu1";
  seen.target = "reu2";
  seen.covariance = Matrix6d::Identity() * 0.01;
  r.detections.push_back(seen);
  d.robots.push_back(r);
  return d;
}

inline const DatasetFixture& Fixture() {
  static const DatasetFixture fixture = [] {
    DatasetFixture f;
    f.dir = Scratch::Dir() / "dataset";
    const Dataset d = FixtureDataset();
    if (!WriteDatasetMetadata(f.dir.string(), d).ok()) std::abort();
    ScanCloud cloud;
    cloud.xyz = Eigen::Matrix3Xf::Ones(3, 4);
    for (int i = 0; i < 2; ++i) {
      if (!WriteScan(ScanPath((f.dir / "reu1").string(), i), cloud).ok()) std::abort();
    }
    f.dataset_yaml = *ReadFileToString((f.dir / "dataset.yaml").string());
    f.detections_csv = *ReadFileToString((f.dir / "reu1" / "detections.csv").string());
    if (!ReadDataset(f.dir.string()).ok()) std::abort();  // the fixture itself must be valid
    return f;
  }();
  return fixture;
}

// What every dataset ReadDataset accepts keeps: ids in the key range, names unique, one
// stamp per scan, detections with finite poses.
inline void CheckAccepted(const Dataset& d) {
  for (const RobotDataset& r : d.robots) {
    CMAP_FUZZ_CHECK(r.id >= 0 && r.id < 52);
    CMAP_FUZZ_CHECK(r.scan_stamps.size() == r.scan_paths.size());
    for (const RobotDetection& det : r.detections) {
      CMAP_FUZZ_CHECK(det.T_observer_target.translation.allFinite());
      CMAP_FUZZ_CHECK(det.covariance.allFinite());
    }
  }
}

}  // namespace cmap::fuzz
