#include "simulation/simulator.h"

#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>

#include "common/clock.h"
#include "map/map_io.h"
#include "simulation/random.h"
#include "simulation/sensors.h"

namespace cmap::sim {
namespace {

// Random stream ids, so each use of the seed is independent of the others.
// A stream of its own for false detections, so that asking for them leaves
// every true measurement of the run as it was.
// Scan stamp jitter likewise, so a field recording measures what the idealised one does.
enum Stream : uint64_t {
  kOdometryStream = 1,
  kDetectionStream = 2,
  kScanStream = 3,
  kFalseDetectionStream = 4,
  kScanStampStream = 5
};

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

RobotDataset MakeRobotDataset(const RobotOptions& r) {
  RobotDataset d;
  d.name = r.name;
  d.id = r.id;
  d.platform = r.platform;
  d.odom_frame = r.name + "/odom";
  d.body_frame = r.name + "/base_link";
  d.sensor = r.sensor;
  return d;
}

// From the truth the simulator keeps, so a recording without ground truth is summarised
// all the same. The odometry is sampled with truth.at_odometry, index for index.
RobotSummary Summarise(const RobotDataset& d, const RobotTruth& truth) {
  const Trajectory& gt = truth.at_odometry;
  RobotSummary s;
  s.name = d.name;
  s.frames = int(truth.at_scans.size());
  s.path_length_m = PathLength(gt);
  s.relative_drift_percent = RelativeDriftPercent(gt, d.odometry, {50.0, 100.0});
  const Pose3 end_estimate = truth.T_world_odom * d.odometry.back().T_world_body;
  s.endpoint_drift_percent =
      s.path_length_m > 0
          ? 100.0 * TranslationDistance(end_estimate, gt.back().T_world_body) / s.path_length_m
          : 0.0;
  s.detections = int(d.detections.size());
  return s;
}

// `trajectory` with each stamp replaced by `clock(stamp)`.
template <typename Clock>
Trajectory Restamped(Trajectory trajectory, Clock clock) {
  for (StampedPose& p : trajectory) p.stamp_s = clock(p.stamp_s);
  return trajectory;
}

// Steps 2-3 for robot r: its truth at each scan and at the odometry rate on the team clock,
// odometry integrated from the latter, and what the dataset holds stamped on the clock it
// is written on (recording.h): odometry and scans on the robot's, ground truth on the true.
void RecordRobot(const Scenario& s, const Scene& scene, const TimedPath& path, size_t r,
                 RobotDataset* d, RobotTruth* truth) {
  const RobotOptions& options = s.robots[r];
  truth->recording = PlanRecording(s.recording, options.name, options.sensor.rate_hz,
                                   std::min(path.duration_s(), s.duration_s));
  const RobotRecording& rec = truth->recording;
  const auto team_clock = [&](double local_s) { return rec.TeamTime(local_s); };
  truth->at_scans = Restamped(SampleTrajectoryOver(scene, path, options.chassis, rec.scan_rate_hz,
                                                   0, rec.num_scans - 1),
                              team_clock);
  truth->at_odometry =
      Restamped(SampleTrajectoryOver(scene, path, options.chassis, rec.odometry_rate_hz,
                                     rec.first_odometry, rec.last_odometry),
                team_clock);
  Rng rng(DeriveSeed(s.seed, {kOdometryStream, uint64_t(options.id)}));
  OdometryResult odom = SimulateOdometry(truth->at_odometry, options.odometry, rng);
  truth->T_world_odom = odom.T_world_odom;
  d->odometry = Restamped(std::move(odom.odometry), [&](double t) { return rec.RobotStamp(t); });
  if (s.recording.groundtruth) {
    d->groundtruth = Restamped(truth->at_odometry, [&](double t) { return rec.TrueStamp(t); });
    d->T_world_odom = odom.T_world_odom;
  }
  Rng stamp_rng(DeriveSeed(s.seed, {kScanStampStream, uint64_t(options.id)}));
  d->scan_stamps = ScanStamps(rec, stamp_rng);
  d->scan_paths.resize(rec.num_scans);
}

// The sensor models of one robot, built once per run.
struct RobotSensors {
  std::unique_ptr<LidarModel> lidar;
  std::unique_ptr<StereoModel> stereo;
};

struct ScanJobs {
  std::vector<std::pair<int, int>> jobs;  // (robot, frame)
  std::atomic<size_t> next{0};
  std::atomic<int> done{0};
  std::atomic<long> points{0};
  std::atomic<long> lidar_ns{0}, stereo_ns{0};
  std::atomic<int> lidar_scans{0}, stereo_scans{0};
  std::mutex error_mutex;  // guards `error`
  Status error;
};

void ScanWorker(const Scenario& scenario, const SimulatedTeam& team,
                const std::vector<RobotSensors>& sensors, ScanJobs& work) {
  for (size_t j = work.next++; j < work.jobs.size(); j = work.next++) {
    const auto [r, k] = work.jobs[j];
    const RobotDataset& robot = team.dataset.robots[r];
    const Pose3 T_world_sensor =
        team.truth[r].at_scans[k].T_world_body * robot.sensor.T_body_sensor;
    Rng rng(DeriveSeed(scenario.seed, {kScanStream, uint64_t(robot.id), uint64_t(k)}));
    const double cpu0 = ThreadCpuSeconds();
    const ScanCloud cloud = sensors[r].lidar
                                ? sensors[r].lidar->Scan(team.world.scene, T_world_sensor, rng)
                                : sensors[r].stereo->Scan(team.world.scene, T_world_sensor, rng);
    const long ns = long(1e9 * (ThreadCpuSeconds() - cpu0));
    (sensors[r].lidar ? work.lidar_ns : work.stereo_ns) += ns;
    ++(sensors[r].lidar ? work.lidar_scans : work.stereo_scans);
    work.points += long(cloud.xyz.cols());
    const Status written = WriteScan(robot.scan_paths[k], cloud);
    if (!written.ok()) {
      std::lock_guard<std::mutex> lock(work.error_mutex);
      if (work.error.ok()) work.error = written;
      work.next = work.jobs.size();  // stop everyone
    }
    ++work.done;
  }
}

std::vector<RobotSensors> MakeSensors(const Scenario& s) {
  std::vector<RobotSensors> out(s.robots.size());
  const float exposure =
      StereoModel::ExposureFor(s.world.regolith_albedo, s.world.sun_elevation_deg);
  for (size_t r = 0; r < s.robots.size(); ++r) {
    const SensorCalib& c = s.robots[r].sensor;
    if (c.kind == SensorKind::kLidar) out[r].lidar = std::make_unique<LidarModel>(c.lidar);
    if (c.kind == SensorKind::kStereo)
      out[r].stereo = std::make_unique<StereoModel>(c.stereo, s.world.SunDirection(), exposure);
  }
  return out;
}

// Step 6: the true surface as a GeoTIFF in the dataset folder, named in `dataset`.
Status WriteGroundTruthElevation(const SimulatedTeam& team, const SimulationOptions& options,
                                 Dataset* dataset) {
  const map::ElevationGrid truth = SampleGroundTruthElevation(
      team.world.scene, dataset->robots, options.groundtruth_elevation, dataset->world_frame);
  const std::string name = "groundtruth_elevation.tif";
  CMAP_RETURN_IF_ERROR(
      map::WriteElevationGeoTiff((std::filesystem::path(options.out_dir) / name).string(), truth));
  dataset->groundtruth_elevation = name;
  return Status::Ok();
}

// Robot r's share of the scenario's false detections (spread evenly over
// the robots), merged into its true ones in stamp order.
void AddFalseDetections(const Scenario& s, size_t r, const std::vector<DetectableRobot>& detectable,
                        std::vector<RobotDetection>* detections) {
  const int n = static_cast<int>(s.robots.size()), total = s.outliers.false_detections;
  const int count = total / n + (static_cast<int>(r) < total % n ? 1 : 0);
  if (count <= 0) return;
  Rng rng(DeriveSeed(s.seed, {kFalseDetectionStream, uint64_t(s.robots[r].id)}));
  const auto extra = SimulateFalseDetections(detectable[r], detectable, count, rng);
  detections->insert(detections->end(), extra.begin(), extra.end());
  std::stable_sort(detections->begin(), detections->end(),
                   [](const RobotDetection& a, const RobotDetection& b) { return a.stamp_s < b.stamp_s; });
}

}  // namespace

SimulatedTeam SimulateTeam(const Scenario& s) {
  // Step 1: paths, then the world around their corridors.
  std::vector<TimedPath> paths;
  std::vector<Corridor> corridors;
  for (const RobotOptions& r : s.robots) {
    paths.emplace_back(PathPolyline(r.trajectory), r.trajectory);
    corridors.push_back(
        {paths.back().Sample(0.5), 0.5 * std::max(r.chassis.track_m, r.chassis.wheelbase_m) + 0.3});
  }
  SimulatedTeam team{GenerateWorld(s.world, s.seed, corridors), {}, {}, {}};
  team.dataset.name = s.name;
  team.dataset.scenario = s.source_path;
  team.dataset.seed = s.seed;
  if (team.world.reference_box_solid >= 0 && s.recording.groundtruth) {
    const Solid& box = team.world.scene.solids()[team.world.reference_box_solid];
    team.dataset.reference_box =
        ReferenceBox{box.center_m.cast<double>(), 2.0 * box.half_extent_m.cast<double>(),
                     s.world.reference_box.yaw_deg * M_PI / 180.0};
  }
  // Steps 2-3: ground truth on the terrain and odometry.
  team.truth.resize(s.robots.size());
  for (size_t r = 0; r < s.robots.size(); ++r) {
    RobotDataset d = MakeRobotDataset(s.robots[r]);
    RecordRobot(s, team.world.scene, paths[r], r, &d, &team.truth[r]);
    team.dataset.robots.push_back(std::move(d));
  }
  // Step 4: detections on the team clock, once every ground truth exists.
  std::vector<DetectableRobot> detectable;
  for (size_t r = 0; r < s.robots.size(); ++r)
    detectable.push_back({s.robots[r].name, &team.truth[r].at_odometry,
                          s.robots[r].sensor.T_body_sensor, s.robots[r].detector,
                          team.truth[r].recording.start_s});
  for (size_t r = 0; r < s.robots.size(); ++r) {
    Rng rng(DeriveSeed(s.seed, {kDetectionStream, uint64_t(s.robots[r].id)}));
    auto& detections = team.dataset.robots[r].detections;
    detections = SimulateDetections(team.world.scene, detectable[r], detectable, rng);
    AddFalseDetections(s, r, detectable, &detections);
    for (RobotDetection& d : detections) d.stamp_s = team.truth[r].recording.RobotStamp(d.stamp_s);
    team.robots.push_back(Summarise(team.dataset.robots[r], team.truth[r]));
  }
  return team;
}

StatusOr<SimulationSummary> RunSimulation(const Scenario& scenario,
                                          const SimulationOptions& options) {
  std::string error;
  if (!scenario.IsValid(&error)) return InvalidArgument(error);
  if (options.out_dir.empty() || options.num_threads < 1 || options.num_threads > 256)
    return InvalidArgument("simulation: out_dir must be set and num_threads in [1, 256]");
  if (!options.groundtruth_elevation.IsValid(&error)) return InvalidArgument(error);
  const auto start = std::chrono::steady_clock::now();
  SimulatedTeam team = SimulateTeam(scenario);
  SimulationSummary summary;
  summary.world_s = Seconds(start);
  ScanJobs work;
  for (size_t r = 0; r < team.dataset.robots.size(); ++r) {
    RobotDataset& robot = team.dataset.robots[r];
    const std::string dir = (std::filesystem::path(options.out_dir) / robot.name).string();
    for (size_t k = 0; k < robot.scan_paths.size(); ++k) {
      robot.scan_paths[k] = ScanPath(dir, int(k));
      work.jobs.emplace_back(int(r), int(k));
    }
  }
  std::error_code made;
  std::filesystem::create_directories(options.out_dir, made);
  if (made) return IoError(fmt::format("{}: {}", options.out_dir, made.message()));
  const auto truth_start = std::chrono::steady_clock::now();
  if (scenario.recording.groundtruth)
    CMAP_RETURN_IF_ERROR(WriteGroundTruthElevation(team, options, &team.dataset));
  summary.groundtruth_elevation_s = Seconds(truth_start);
  CMAP_RETURN_IF_ERROR(WriteDatasetMetadata(options.out_dir, team.dataset));
  // Step 5: scans on worker threads; progress is reported from this thread.
  const std::vector<RobotSensors> sensors = MakeSensors(scenario);
  const auto scans_start = std::chrono::steady_clock::now();
  std::vector<std::thread> workers;
  for (int t = 0; t < options.num_threads; ++t)
    workers.emplace_back(ScanWorker, std::cref(scenario), std::cref(team), std::cref(sensors),
                         std::ref(work));
  const int total = int(work.jobs.size());
  while (work.done < total && work.next < work.jobs.size()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (options.progress) options.progress({work.done.load(), total, Seconds(start)});
  }
  for (auto& w : workers) w.join();
  CMAP_RETURN_IF_ERROR(work.error);
  if (options.progress) options.progress({work.done.load(), total, Seconds(start)});
  summary.scans_s = Seconds(scans_start);
  summary.robots = team.robots;
  summary.num_rocks = team.world.num_rocks;
  summary.num_craters = team.world.num_craters;
  summary.scans = total;
  summary.mean_points_per_scan = total > 0 ? double(work.points) / total : 0.0;
  if (work.lidar_scans > 0)
    summary.ray_cast_ms_per_lidar_scan = 1e-6 * double(work.lidar_ns) / work.lidar_scans;
  if (work.stereo_scans > 0)
    summary.ray_cast_ms_per_stereo_frame = 1e-6 * double(work.stereo_ns) / work.stereo_scans;
  return summary;
}

}  // namespace cmap::sim
