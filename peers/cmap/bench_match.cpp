// `cmap bench match`: per-stage time per scan of the submap-matching pipeline
// (src/matching) on the real fast_gicp lidar pair and on a simulated 16-beam
// lunar scan, each scan re-posed as in issue 6's accuracy protocol; with
// --accuracy also the success counts on all four registration pairs of
// ../shared/data. --write-docs records the result in the "Matching" section of
// docs/BENCHMARKS.md. Times are the matching thread's CPU time (one core).
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cmap/bench_record.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "matching/options_yaml.h"
#include "matching/registration_eval.h"
#include "matching/scan_io.h"
#include "simulation/sensors.h"
#include "simulation/world.h"

namespace cmap::cli {
namespace {

using matching::MatchingOptions;
using matching::PointCloud;
using matching::ReposeOptions;
using matching::ReposeSummary;
using matching::StageTimings;

struct BenchMatchArgs {
  std::string cloud;  // --cloud: time this scan (against --target, default itself)
  std::string target;
  std::string config;  // matching options YAML (default: the built-in defaults)
  int trials = 20;
  bool json = false;
  bool accuracy = false;
  bool write_docs = false;
};

// One registration case: a source re-posed against a target with a reference.
struct Case {
  std::string name;
  PointCloud source, target;
  Pose3 T_target_source;
  MatchingOptions options;
  ReposeOptions protocol;
  std::string reference;  // where T_target_source comes from
};

StatusOr<Pose3> ReadMatrixFile(const std::string& path, const std::string& row_prefix = "") {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open " + path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!row_prefix.empty()) {  // a row of libpointmatcher's carCloudList.csv
    const auto at = text.find(row_prefix);
    if (at == std::string::npos) return NotFound(row_prefix + " not in " + path);
    text = text.substr(at + row_prefix.size(), text.find('\n', at) - at - row_prefix.size());
  }
  std::replace(text.begin(), text.end(), ',', ' ');
  std::istringstream numbers(text);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) numbers >> m(i / 4, i % 4);
  if (!numbers) return InvalidArgument(path + ": expected a 4x4 matrix");
  return Pose3::FromMatrix(m).Normalized();
}

Pose3 RowMajor(const double (&m)[12]) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 12; ++i) T(i / 4, i % 4) = m[i];
  return Pose3::FromMatrix(T).Normalized();
}

StatusOr<Case> PairCase(const std::string& name, const std::string& source_path,
                        const std::string& target_path, StatusOr<Pose3> reference,
                        const MatchingOptions& options, const std::string& note) {
  StatusOr<PointCloud> source = matching::ReadPointCloud(source_path);
  if (!source.ok()) return source.status();
  StatusOr<PointCloud> target = matching::ReadPointCloud(target_path);
  if (!target.ok()) return target.status();
  if (!reference.ok()) return reference.status();
  return Case{name, std::move(*source), std::move(*target), *reference, options, {}, note};
}

StatusOr<Case> FastGicpCase(const std::string& data, const MatchingOptions& options) {
  const std::string dir = data + "/pointclouds_lidar_gicp/";
  return PairCase("fast_gicp lidar 251371071 -> 251370668", dir + "fast_gicp/251371071.pcd",
                  dir + "fast_gicp/251370668.pcd",
                  ReadMatrixFile(dir + "small_gicp/T_target_source.txt"), options,
                  "small_gicp T_target_source.txt");
}

// The four pairs of issue 6 with the options each is run with.
std::vector<StatusOr<Case>> AccuracyCases(const std::string& data, const MatchingOptions& lidar) {
  std::vector<StatusOr<Case>> cases;
  cases.push_back(FastGicpCase(data, lidar));
  const std::string lpm = data + "/pointclouds_libpointmatcher/";
  cases.push_back(PairCase("libpointmatcher car_cloud401 -> 400", lpm + "car_cloud401.csv",
                           lpm + "car_cloud400.csv",
                           ReadMatrixFile(lpm + "carCloudList.csv", "car_cloud401.csv,"), lidar,
                           "carCloudList.csv gT(401)"));
  // No reference ships with the room scans: PCL GICP (5 cm voxels, 0.4/0.2/0.1 m
  // correspondence distances) from the NDT tutorial's initial guess in the README;
  // two other starts and 3 cm voxels agree within 4 mm and 0.05 deg.
  const double room[12] = {0.756702065,  -0.653402150, 0.021623664, 1.967627406,
                           0.653242707,  0.757005215,  0.014738513, 0.055938978,
                           -0.025999397, 0.002972832,  0.999657512, 0.026445059};
  const std::string tut = data + "/pointclouds_pcl_data/tutorials/";
  cases.push_back(PairCase("pcl_data room_scan2 -> room_scan1", tut + "room_scan2.pcd",
                           tut + "room_scan1.pcd", RowMajor(room),
                           matching::ScaleLengths(lidar, 0.3), "GICP from the README guess"));
  // bun0 -> bun4: PCL GICP (all points, 20/10/5 mm) started from python-pcl's
  // published bun0Tobun4; median nearest neighbour 3.4 mm (GICP from identity
  // stops in a worse minimum at 6.4 mm).
  const double bunny[12] = {0.835099041, -0.024809292, -0.549539745, 0.039590240,
                            0.013055423, 0.999594986,  -0.025287831, 0.000295534,
                            0.549944580, 0.013943370,  0.835084617,  0.038167816};
  const std::string test = data + "/pointclouds_pcl/test/";
  // The repository holds docs/BENCHMARKS.md and configs/.
  const auto repository = std::filesystem::path(BenchmarksDocPath()).parent_path().parent_path();
  StatusOr<MatchingOptions> object = matching::LoadMatchingOptions(
      (repository / "configs/matching/tabletop_object.yaml").string());
  if (!object.ok()) {
    cases.push_back(object.status());
    return cases;
  }
  StatusOr<Case> bun = PairCase("pcl bun0 -> bun4", test + "bun0.pcd", test + "bun4.pcd",
                                RowMajor(bunny), *object, "GICP from python-pcl's bun0Tobun4");
  if (bun.ok()) {  // 0.5-3 cm re-posings; 1 % of the bounding-box diagonal
    bun->protocol.min_translation_m = 0.005;
    bun->protocol.max_translation_m = 0.03;
    bun->protocol.max_translation_error_m = 0.0024;
  }
  cases.push_back(std::move(bun));
  return cases;
}

// 16-beam lidar on a simulated lunar terrain (src/simulation): the query and
// the keyframe are each `scans` revolutions along a 1 m-per-scan drive, merged
// in the frame of their first scan (a submap, as the robots build them from
// odometry; one revolution alone is too sparse to describe). The two submaps
// start 2 m and 8.6 deg apart. Ground truth is exact.
Case SimulatedLidarCase(const MatchingOptions& options, int scans) {
  sim::WorldOptions world_options;
  world_options.size_m = 160.0;
  const sim::World world = sim::GenerateWorld(world_options, 7, {});
  const sim::LidarModel lidar{LidarIntrinsics{}};
  const auto pose_at = [&](double x, double y, double yaw) {
    const double z = world.scene.HeightAt(static_cast<float>(x), static_cast<float>(y)) + 1.2;
    return Pose3(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(x, y, z));
  };
  sim::Rng rng(11);
  const auto submap = [&](double x, double y, double yaw) {
    const Pose3 T_world_first = pose_at(x, y, yaw);
    PointCloud cloud;
    for (int k = 0; k < scans; ++k) {
      const Pose3 T_world_sensor = pose_at(x + k * std::cos(yaw), y + k * std::sin(yaw), yaw);
      const Pose3 T_first_sensor = T_world_first.Inverse() * T_world_sensor;
      const ScanCloud scan = lidar.Scan(world.scene, T_world_sensor, rng);
      for (Eigen::Index i = 0; i < scan.xyz.cols(); ++i) {
        cloud.points.push_back((T_first_sensor * scan.xyz.col(i).cast<double>()).cast<float>());
      }
    }
    return std::pair(cloud, T_world_first);
  };
  const auto [target, T_world_target] = submap(0.0, 0.0, 0.0);
  const auto [source, T_world_source] = submap(1.8, 0.8, 0.15);
  return Case{fmt::format("simulated 16-beam lunar, {} scan{}", scans, scans > 1 ? "s" : ""),
              source,
              target,
              T_world_target.Inverse() * T_world_source,
              options,
              {},
              "simulation ground truth"};
}

struct Percentiles {
  double median = 0.0, p95 = 0.0;
};

Percentiles Of(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)]; };
  return {at(0.5), at(0.95)};
}

const std::vector<std::pair<const char*, double StageTimings::*>> kStages = {
    {"filter", &StageTimings::filter_ms},
    {"normals", &StageTimings::normals_ms},
    {"keypoints", &StageTimings::keypoints_ms},
    {"descriptors", &StageTimings::descriptors_ms},
    {"matching", &StageTimings::matching_ms},
    {"svd", &StageTimings::svd_ms},
    {"icp", &StageTimings::icp_ms}};

nlohmann::json StageJson(const ReposeSummary& summary) {
  nlohmann::json stages;
  std::vector<double> total;
  for (const auto& [name, field] : kStages) {
    std::vector<double> v;
    for (const auto& t : summary.trials) v.push_back(t.timings.*field);
    const Percentiles p = Of(v);
    stages[name] = {{"median_ms", p.median}, {"p95_ms", p.p95}};
  }
  for (const auto& t : summary.trials) total.push_back(t.timings.total_ms());
  const Percentiles p = Of(total);
  stages["total"] = {{"median_ms", p.median}, {"p95_ms", p.p95}};
  return stages;
}

nlohmann::json CaseJson(const Case& c, const ReposeSummary& s) {
  return {{"name", c.name},
          {"reference", c.reference},
          {"source_points", c.source.size()},
          {"scans", s.trials.size()},
          {"successes", s.successes},
          {"median_rotation_error_deg", s.median_rotation_error_deg},
          {"median_translation_error_m", s.median_translation_error_m},
          {"stages", StageJson(s)}};
}

std::string TimingTable(const nlohmann::json& cases) {
  std::string t = "| scan | points | recovered |";
  std::string rule = "|---|---:|---:|";
  for (const auto& [name, field] : kStages) t += fmt::format(" {} |", name), rule += "---:|";
  t += " **total** |\n" + rule + "---:|\n";
  for (const auto& c : cases) {
    if (c.contains("error")) {
      t += fmt::format("| {} | {} | target failed: {} |\n", c["name"].get<std::string>(),
                       c["source_points"].get<int>(), c["error"].get<std::string>());
      continue;
    }
    t += fmt::format("| {} | {} | {}/{} |", c["name"].get<std::string>(),
                     c["source_points"].get<int>(), c["successes"].get<int>(),
                     c["scans"].get<int>());
    for (const auto& [name, field] : kStages) {
      t += fmt::format(" {:.1f} / {:.1f} |", c["stages"][name]["median_ms"].get<double>(),
                       c["stages"][name]["p95_ms"].get<double>());
    }
    t += fmt::format(" **{:.1f}** / {:.1f} |\n", c["stages"]["total"]["median_ms"].get<double>(),
                     c["stages"]["total"]["p95_ms"].get<double>());
  }
  return t;
}

std::string AccuracyTable(const nlohmann::json& cases) {
  std::string t =
      "| pair | reference | recovered | median rotation error | median translation error |\n"
      "|---|---|---:|---:|---:|\n";
  for (const auto& c : cases) {
    if (c.contains("error")) {
      t += fmt::format("| {} | {} | target failed: {} | | |\n", c["name"].get<std::string>(),
                       c["reference"].get<std::string>(), c["error"].get<std::string>());
      continue;
    }
    t += fmt::format("| {} | {} | {}/{} | {:.3f} deg | {:.4f} m |\n", c["name"].get<std::string>(),
                     c["reference"].get<std::string>(), c["successes"].get<int>(),
                     c["scans"].get<int>(), c["median_rotation_error_deg"].get<double>(),
                     c["median_translation_error_m"].get<double>());
  }
  return t;
}

// A case whose target yields no features is reported as such, not as an error
// of the whole run: a feature-poor scan is a result.
nlohmann::json Run(const Case& c, int trials) {
  ReposeOptions protocol = c.protocol;
  protocol.trials = trials;
  const StatusOr<ReposeSummary> s =
      matching::RunReposeTrials(c.source, c.target, c.T_target_source, c.options, protocol);
  if (s.ok()) return CaseJson(c, *s);
  return {{"name", c.name},  {"reference", c.reference}, {"source_points", c.source.size()},
          {"scans", trials}, {"successes", 0},           {"error", s.status().ToString()}};
}

// The stage with the largest median in each timed case, computed from this run.
std::string DominantStages(const nlohmann::json& timing) {
  std::string text;
  for (const auto& c : timing) {
    if (c.contains("error")) continue;
    std::string stage;
    double worst = -1.0, total = c["stages"]["total"]["median_ms"].get<double>();
    for (const auto& [name, field] : kStages) {
      const double ms = c["stages"][name]["median_ms"].get<double>();
      if (ms > worst) worst = ms, stage = name;
    }
    text += fmt::format("{}{}: {} ({:.0f} % of the median total)", text.empty() ? "" : "; ",
                        c["name"].get<std::string>(), stage, total > 0 ? 100.0 * worst / total : 0.0);
  }
  return text.empty() ? "" : "Largest stage per scan in this run: " + text + ".\n";
}

std::string Report(const BenchMatchArgs& args, const nlohmann::json& timing,
                   const nlohmann::json& accuracy, const BenchStart& start) {
  std::string text = fmt::format(
      "## Matching\n\nEach scan is re-posed by a seeded random transform (10-45 deg, 0.5-3 m) and matched "
      "globally against the stored target keyframe; milliseconds of the matching thread's CPU "
      "time per scan, median / p95 over {} scans, one core. Target: median total <= 100 ms. The simulated "
      "scans come from src/simulation (16 beams, +-15 deg, 3 cm noise, sensor 1.2 m above cratered terrain); "
      "the 10-scan case merges 10 revolutions along 10 m of drive, as the robots build keyframes.\n\n",
      args.trials);
  text += TimingTable(timing) + "\n" + DominantStages(timing);
  if (!accuracy.empty()) {
    text +=
        "\nRecovered: accepted and within 2 deg and 5 cm of the reference (bunny: 1 % of its "
        "bounding-box diagonal, 2.4 mm, with 0.5-3 cm re-posings). Options: "
        "configs/matching/default.yaml for the lidar pairs, its lengths times 0.3 for the "
        "room, configs/matching/tabletop_object.yaml for the bunny.\n\n" +
        AccuracyTable(accuracy);
  }
  return text + "\n" + BenchFooter(start);
}

int Fail(const std::string& message) {
  std::cerr << "cmap bench match: " << message << "\n";
  return 1;
}

// Appends each case's result to `out`; the first failure ends the run.
Status RunAll(const std::vector<StatusOr<Case>>& cases, int trials, nlohmann::json* out) {
  for (const auto& c : cases) {
    if (!c.ok()) return c.status();
    out->push_back(Run(*c, trials));
  }
  return Status::Ok();
}

int RunBenchMatch(const BenchMatchArgs& args) {
  const BenchStart start = StartBench();
  MatchingOptions options;
  if (!args.config.empty()) {
    StatusOr<MatchingOptions> loaded = matching::LoadMatchingOptions(args.config);
    if (!loaded.ok()) return Fail(loaded.status().message());
    options = *loaded;
  }
  const std::string data = SharedDataDir();
  std::vector<StatusOr<Case>> timing_cases;
  if (!args.cloud.empty()) {
    timing_cases.push_back(PairCase(args.cloud, args.cloud,
                                    args.target.empty() ? args.cloud : args.target,
                                    Pose3::Identity(), options, "identity"));
  } else {
    timing_cases.push_back(FastGicpCase(data, options));
    timing_cases.push_back(SimulatedLidarCase(options, 1));
    timing_cases.push_back(SimulatedLidarCase(options, 10));
  }
  nlohmann::json timing = nlohmann::json::array(), accuracy = nlohmann::json::array();
  const Status timed = RunAll(timing_cases, args.trials, &timing);
  if (!timed.ok()) return Fail(timed.message());
  if (args.accuracy) {
    const Status scored = RunAll(AccuracyCases(data, options), 20, &accuracy);
    if (!scored.ok()) return Fail(scored.message());
  }
  const std::string report = Report(args, timing, accuracy, start);
  if (args.json) {
    std::cout << nlohmann::json{{"timing", timing}, {"accuracy", accuracy}}.dump(2) << "\n";
  } else {
    std::cout << report;
  }
  std::string error;
  if (args.write_docs && !UpdateBenchmarksSection("bench-match", report, &error)) {
    return Fail(error);
  }
  return 0;
}

}  // namespace

void RegisterBenchMatchCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchMatchArgs>();
  CLI::App* cmd = bench.add_subcommand(
      "match", "Per-stage time per scan of submap matching (real lidar pair, simulated scan)");
  cmd->add_option("--cloud", args->cloud, "time this scan instead (PCD or xyz text)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--target", args->target, "the keyframe --cloud is matched to (default: itself)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--config", args->config, "matching options YAML")->check(CLI::ExistingFile);
  cmd->add_option("--trials", args->trials, "re-posed scans per case")->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_flag("--accuracy", args->accuracy, "also run the four registration pairs of issue 6");
  cmd->add_flag("--write-docs", args->write_docs, "record the result in docs/BENCHMARKS.md");
  cmd->callback([args, &exit_code] { exit_code = RunBenchMatch(*args); });
}

}  // namespace cmap::cli
