#include "peers/peer/peer_config.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <functional>

#include "io/dataset_yaml.h"
#include "mapping/front_end_yaml.h"

namespace cmap::peers {
namespace {

using SectionReader = std::function<void(YamlMapReader&)>;

// Reads the optional section `key` of `top` with `read`; absent sections
// keep their defaults.
Status ReadSection(YamlMapReader& top, const std::string& key, const SectionReader& read) {
  const YAML::Node node = top.Child(key, false);
  if (!node.IsDefined()) return top.status();
  YamlMapReader section(node, key, top.file());
  read(section);
  return section.Finish();
}

// Reads a string-valued `key` through `parse` (which returns false on an
// unknown spelling).
template <typename T>
void ReadEnum(YamlMapReader& r, const std::string& key, T* out,
              const std::function<bool(const std::string&, T*)>& parse, const char* choices) {
  if (!r.Has(key)) return;
  std::string text;
  r.Optional(key, &text);
  if (r.status().ok() && !parse(text, out)) r.Fail(key, fmt::format("must be one of {}", choices));
}

void ReadDds(YamlMapReader& r, DdsOptions* o) {
  r.Optional("domain_id", &o->domain_id)
      .Optional("loopback_only", &o->loopback_only)
      .Optional("interface", &o->interface_address)
      .Optional("initial_peers", &o->initial_peers)
      .Optional("liveliness_lease_s", &o->liveliness_lease_s)
      .Optional("participant_lease_s", &o->participant_lease_s)
      .Optional("participant_announcement_s", &o->participant_announcement_s)
      .Optional("consensus_history_depth", &o->consensus_history_depth)
      .Optional("heartbeat_period_s", &o->heartbeat_period_s)
      .Optional("max_instances_per_neighbour", &o->max_instances_per_neighbour)
      .Optional("max_bytes_per_s_per_neighbour", &o->max_bytes_per_s_per_neighbour);
}

void ReadData(YamlMapReader& r, PeerConfig* c) {
  r.Optional("g2o_folder", &c->g2o_folder)
      .Optional("dataset", &c->dataset)
      .Optional("front_end", &c->front_end_config);
  ReadEnum<InformationPolicy>(r, "information", &c->information,
      [](const std::string& s, InformationPolicy* p) {
        if (s == "strict") *p = InformationPolicy::kStrict;
        else if (s == "repair") *p = InformationPolicy::kRepair;
        else return false;
        return true;
      }, "strict, repair");
}

void ReadConsensus(YamlMapReader& r, consensus::AgentOptions* o) {
  ReadEnum<consensus::Mode>(r, "mode", &o->mode, [](const std::string& s, consensus::Mode* m) {
    if (s == "full") *m = consensus::Mode::kFull;
    else if (s == "dgs") *m = consensus::Mode::kDgs;
    else return false;
    return true;
  }, "full, dgs");
  ReadEnum<ChordalWeights>(r, "weights", &o->weights, [](const std::string& s, ChordalWeights* w) {
    if (s == "information") *w = ChordalWeights::kInformation;
    else if (s == "unit") *w = ChordalWeights::kUnit;
    else return false;
    return true;
  }, "information, unit");
  r.Optional("flagged_initialisation", &o->flagged_initialisation)
      .Optional("gamma", &o->gamma)
      .Optional("rotation_change_tolerance", &o->rotation_change_tolerance)
      .Optional("pose_change_tolerance", &o->pose_change_tolerance)
      .Optional("refine_relative_decrease", &o->refine_relative_decrease)
      .Optional("refine_step_m", &o->refine_step_m)
      .Optional("max_sweeps_per_phase", &o->max_sweeps_per_phase)
      .Optional("refine_local_iterations", &o->refine_local_iterations)
      .Optional("refine_gamma", &o->refine_gamma)
      .Optional("coarse_interval", &o->coarse_interval)
      .Optional("coarse_chunk_poses", &o->coarse_chunk_poses)
      .Optional("full_mode_initialisation_sweeps", &o->full_mode_initialisation_sweeps)
      .Optional("warm_start_rounds", &o->warm_start_rounds)
      .Optional("resend_interval_s", &o->resend_interval_s)
      .Optional("silence_timeout_s", &o->silence_timeout_s);
  if (r.Has("loss")) {
    std::string text;
    r.Optional("loss", &text);
    auto loss = RobustLoss::Parse(text);
    if (!loss.ok()) {
      r.Fail("loss", loss.status().message());
    } else {
      o->local_solver.SetLoss(*loss);
    }
  }
}

void ReadLoop(YamlMapReader& r, PeerLoopOptions* o) {
  r.Optional("idle_sleep_s", &o->idle_sleep_s)
      .Optional("startup_wait_s", &o->startup_wait_s)
      .Optional("persist_interval_s", &o->persist_interval_s)
      .Optional("status_interval_s", &o->status_interval_s)
      .Optional("team_matching_quiet_s", &o->team_matching_quiet_s)
      .Optional("team_matching_timeout_s", &o->team_matching_timeout_s)
      .Optional("playback_rate", &o->playback_rate)
      .Optional("online_epoch_s", &o->online_epoch_s);
}

void ReadMap(YamlMapReader& r, PeerMapOptions* o) {
  r.Optional("enabled", &o->enabled)
      .Optional("voxel_size_m", &o->voxel_size_m)
      .Optional("scan_stride", &o->scan_stride)
      .Optional("elevation_cell_size_m", &o->elevation_cell_size_m)
      .Optional("max_pending_chunks", &o->max_pending_chunks);
}

// outliers: {pcm: {enabled, probability, loop_closures}, robust: {kernel, scale}}
void ReadOutliers(YamlMapReader& r, PeerOutlierOptions* o) {
  if (Status st = ReadSection(r, "pcm", [&](YamlMapReader& pcm) {
        pcm.Optional("enabled", &o->pcm_enabled)
            .Optional("probability", &o->pcm_probability)
            .Optional("loop_closures", &o->pcm_loop_closures)
            .Optional("data", &o->pcm_data);
      });
      !st.ok()) {
    r.Fail("pcm", st.message());
    return;
  }
  std::string kernel = "none";
  double scale = 1.0;
  bool given = false;
  if (Status st = ReadSection(r, "robust", [&](YamlMapReader& robust) {
        given = true;
        robust.Optional("kernel", &kernel).Optional("scale", &scale);
      });
      !st.ok()) {
    r.Fail("robust", st.message());
    return;
  }
  if (!given) return;
  auto loss = RobustLoss::Parse(kernel == "none" ? kernel : fmt::format("{}:{}", kernel, scale));
  if (!loss.ok()) {
    r.Fail("robust", loss.status().message() + " (kernel: none, huber, cauchy or gnc-tls; scale > 0)");
    return;
  }
  o->robust = *loss;
}

void ReadRos2(YamlMapReader& r, PeerRos2Options* o) {
  r.Optional("enabled", &o->enabled)
      .Optional("publish_period_s", &o->publish_period_s)
      .Optional("map", &o->map)
      .Optional("map_voxel_m", &o->map_voxel_m);
}

void ReadLive(YamlMapReader& r, PeerLiveOptions* o) {
  r.Optional("enabled", &o->enabled)
      .Optional("max_clouds", &o->max_clouds)
      .Optional("end_after_s", &o->end_after_s)
      .Optional("wait_for_data_s", &o->wait_for_data_s)
      .Optional("extrinsic_from_tf", &o->extrinsic_from_tf)
      .Optional("best_effort", &o->best_effort);
}

const char* ModeName(consensus::Mode m) { return m == consensus::Mode::kFull ? "full" : "dgs"; }
const char* WeightsName(ChordalWeights w) {
  return w == ChordalWeights::kInformation ? "information" : "unit";
}

}  // namespace

bool PeerConfig::IsValid(std::string* why) const {
  auto fail = [why](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (robot_id < 0 || robot_id >= kMaxRobots) {
    return fail(fmt::format("robot.id {} is outside 0..{}", robot_id, kMaxRobots - 1));
  }
  std::string inner;
  if (!dds.IsValid(&inner)) return fail("dds: " + inner);
  if (!consensus.IsValid(&inner)) return fail("consensus: " + inner);
  if (!(loop.idle_sleep_s >= 0.0 && loop.idle_sleep_s < 1.0)) {
    return fail("loop.idle_sleep_s must be in [0, 1)");
  }
  if (!(loop.startup_wait_s >= 0.0 && loop.persist_interval_s > 0.0 &&
        loop.status_interval_s > 0.0)) {
    return fail("loop intervals must be positive (startup_wait_s may be 0)");
  }
  if (!(loop.team_matching_quiet_s >= 0.0 && loop.team_matching_timeout_s >= loop.team_matching_quiet_s)) {
    return fail("loop.team_matching_quiet_s must be >= 0 and <= team_matching_timeout_s");
  }
  if (!(loop.playback_rate >= 0.0 && loop.online_epoch_s > 0.0)) {
    return fail("loop.playback_rate must be >= 0 (0: offline) and loop.online_epoch_s > 0");
  }
  if (!g2o_folder.empty() && !dataset.empty()) return fail("data: give g2o_folder or dataset, not both");
  if (!front_end.IsValid(&inner)) return fail(inner);
  if (!map.IsValid(&inner)) return fail(inner);
  if (!outliers.IsValid(&inner)) return fail(inner);
  if (!(ros2.publish_period_s > 0.0)) return fail("ros2.publish_period_s must be positive");
  if (!(ros2.map_voxel_m > 0.0)) return fail("ros2.map_voxel_m must be positive");
  if (!live.IsValid(&inner)) return fail(inner);
  return true;
}

StatusOr<PeerConfig> LoadPeerConfig(const std::string& path) {
  auto node = LoadYamlFile(path);
  if (!node.ok()) return node.status();
  PeerConfig config;
  YamlMapReader top(*node, "", path);
  CMAP_RETURN_IF_ERROR(ReadSection(top, "robot", [&](YamlMapReader& r) {
    r.Required("id", &config.robot_id).Optional("name", &config.robot_name);
  }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "dds", [&](YamlMapReader& r) { ReadDds(r, &config.dds); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "security", [&](YamlMapReader& r) {
    r.Optional("keystore", &config.dds.keystore);
  }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "data", [&](YamlMapReader& r) { ReadData(r, &config); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "consensus", [&](YamlMapReader& r) {
    ReadConsensus(r, &config.consensus);
  }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "loop", [&](YamlMapReader& r) { ReadLoop(r, &config.loop); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "map", [&](YamlMapReader& r) { ReadMap(r, &config.map); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "outliers", [&](YamlMapReader& r) { ReadOutliers(r, &config.outliers); }));
  if (config.outliers.robust) {  // over consensus.loss, for these two kinds
    config.consensus.local_solver.separator_loss = *config.outliers.robust;
    config.consensus.local_solver.loop_closure_loss = *config.outliers.robust;
  }
  CMAP_RETURN_IF_ERROR(ReadSection(top, "ros2", [&](YamlMapReader& r) { ReadRos2(r, &config.ros2); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "live", [&](YamlMapReader& r) { ReadLive(r, &config.live); }));
  CMAP_RETURN_IF_ERROR(ReadSection(top, "output", [&](YamlMapReader& r) {
    r.Optional("dir", &config.output_dir);
  }));
  CMAP_RETURN_IF_ERROR(top.Finish());
  if (!top.Has("robot")) return InvalidArgument(path + ": the robot section (robot.id) is required");
  if (config.robot_name.empty()) config.robot_name = fmt::format("robot{}", config.robot_id);
  if (!config.front_end_config.empty()) {
    auto front_end = mapping::LoadFrontEndOptions(config.front_end_config);
    if (!front_end.ok()) return InvalidArgument(fmt::format("{}: data.front_end: {}", path, front_end.status().message()));
    config.front_end = *front_end;
  }
  std::string why;
  if (!config.IsValid(&why)) return InvalidArgument(fmt::format("{}: {}", path, why));
  return config;
}

std::string PeerConfigToYaml(const PeerConfig& c) {
  const consensus::AgentOptions& a = c.consensus;
  const DdsOptions& d = c.dds;
  YAML::Emitter out;
  out.SetDoublePrecision(15);  // round-trips every value written by hand, without 0.1 -> 0.10000000000000001
  out << YAML::BeginMap;
  out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap << YAML::Key << "id" << YAML::Value
      << c.robot_id << YAML::Key << "name" << YAML::Value << c.robot_name << YAML::EndMap;
  out << YAML::Key << "dds" << YAML::Value << YAML::BeginMap
      << YAML::Key << "domain_id" << YAML::Value << d.domain_id
      << YAML::Key << "loopback_only" << YAML::Value << d.loopback_only
      << YAML::Key << "interface" << YAML::Value << d.interface_address
      << YAML::Key << "initial_peers" << YAML::Value << YAML::Flow << d.initial_peers
      << YAML::Key << "liveliness_lease_s" << YAML::Value << d.liveliness_lease_s
      << YAML::Key << "participant_lease_s" << YAML::Value << d.participant_lease_s
      << YAML::Key << "participant_announcement_s" << YAML::Value << d.participant_announcement_s
      << YAML::Key << "consensus_history_depth" << YAML::Value << d.consensus_history_depth
      << YAML::Key << "heartbeat_period_s" << YAML::Value << d.heartbeat_period_s
      << YAML::Key << "max_instances_per_neighbour" << YAML::Value << d.max_instances_per_neighbour
      << YAML::Key << "max_bytes_per_s_per_neighbour" << YAML::Value << d.max_bytes_per_s_per_neighbour
      << YAML::EndMap;
  out << YAML::Key << "security" << YAML::Value << YAML::BeginMap << YAML::Key << "keystore"
      << YAML::Value << d.keystore << YAML::EndMap;
  out << YAML::Key << "data" << YAML::Value << YAML::BeginMap
      << YAML::Key << "g2o_folder" << YAML::Value << c.g2o_folder
      << YAML::Key << "dataset" << YAML::Value << c.dataset
      << YAML::Key << "front_end" << YAML::Value << c.front_end_config
      << YAML::Key << "information" << YAML::Value
      << (c.information == InformationPolicy::kStrict ? "strict" : "repair") << YAML::EndMap;
  out << YAML::Key << "consensus" << YAML::Value << YAML::BeginMap
      << YAML::Key << "mode" << YAML::Value << ModeName(a.mode)
      << YAML::Key << "weights" << YAML::Value << WeightsName(a.weights)
      << YAML::Key << "flagged_initialisation" << YAML::Value << a.flagged_initialisation
      << YAML::Key << "gamma" << YAML::Value << a.gamma
      << YAML::Key << "rotation_change_tolerance" << YAML::Value << a.rotation_change_tolerance
      << YAML::Key << "pose_change_tolerance" << YAML::Value << a.pose_change_tolerance
      << YAML::Key << "refine_relative_decrease" << YAML::Value << a.refine_relative_decrease
      << YAML::Key << "refine_step_m" << YAML::Value << a.refine_step_m
      << YAML::Key << "max_sweeps_per_phase" << YAML::Value << a.max_sweeps_per_phase
      << YAML::Key << "refine_local_iterations" << YAML::Value << a.refine_local_iterations
      << YAML::Key << "refine_gamma" << YAML::Value << a.refine_gamma
      << YAML::Key << "coarse_interval" << YAML::Value << a.coarse_interval
      << YAML::Key << "coarse_chunk_poses" << YAML::Value << a.coarse_chunk_poses
      << YAML::Key << "full_mode_initialisation_sweeps" << YAML::Value << a.full_mode_initialisation_sweeps
      << YAML::Key << "warm_start_rounds" << YAML::Value << a.warm_start_rounds
      << YAML::Key << "resend_interval_s" << YAML::Value << a.resend_interval_s
      << YAML::Key << "silence_timeout_s" << YAML::Value << a.silence_timeout_s
      << YAML::Key << "loss" << YAML::Value << a.local_solver.odometry_loss.ToString()
      << YAML::EndMap;
  out << YAML::Key << "loop" << YAML::Value << YAML::BeginMap
      << YAML::Key << "idle_sleep_s" << YAML::Value << c.loop.idle_sleep_s
      << YAML::Key << "startup_wait_s" << YAML::Value << c.loop.startup_wait_s
      << YAML::Key << "persist_interval_s" << YAML::Value << c.loop.persist_interval_s
      << YAML::Key << "status_interval_s" << YAML::Value << c.loop.status_interval_s
      << YAML::Key << "team_matching_quiet_s" << YAML::Value << c.loop.team_matching_quiet_s
      << YAML::Key << "team_matching_timeout_s" << YAML::Value << c.loop.team_matching_timeout_s
      << YAML::Key << "playback_rate" << YAML::Value << c.loop.playback_rate
      << YAML::Key << "online_epoch_s" << YAML::Value << c.loop.online_epoch_s
      << YAML::EndMap;
  out << YAML::Key << "map" << YAML::Value << YAML::BeginMap
      << YAML::Key << "enabled" << YAML::Value << c.map.enabled
      << YAML::Key << "voxel_size_m" << YAML::Value << c.map.voxel_size_m
      << YAML::Key << "scan_stride" << YAML::Value << c.map.scan_stride
      << YAML::Key << "elevation_cell_size_m" << YAML::Value << c.map.elevation_cell_size_m
      << YAML::Key << "max_pending_chunks" << YAML::Value << c.map.max_pending_chunks
      << YAML::EndMap;
  const RobustLoss& robust = c.consensus.local_solver.separator_loss;
  const std::string robust_text = robust.ToString();  // kernel:scale
  out << YAML::Key << "outliers" << YAML::Value << YAML::BeginMap
      << YAML::Key << "pcm" << YAML::Value << YAML::BeginMap
      << YAML::Key << "enabled" << YAML::Value << c.outliers.pcm_enabled
      << YAML::Key << "probability" << YAML::Value << c.outliers.pcm_probability
      << YAML::Key << "loop_closures" << YAML::Value << c.outliers.pcm_loop_closures
      << YAML::Key << "data" << YAML::Value << c.outliers.pcm_data << YAML::EndMap
      << YAML::Key << "robust" << YAML::Value << YAML::BeginMap
      << YAML::Key << "kernel" << YAML::Value
      << robust_text.substr(0, robust_text.find(':'))
      << YAML::Key << "scale" << YAML::Value << robust.scale << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "ros2" << YAML::Value << YAML::BeginMap
      << YAML::Key << "enabled" << YAML::Value << c.ros2.enabled
      << YAML::Key << "publish_period_s" << YAML::Value << c.ros2.publish_period_s
      << YAML::Key << "map" << YAML::Value << c.ros2.map
      << YAML::Key << "map_voxel_m" << YAML::Value << c.ros2.map_voxel_m
      << YAML::EndMap;
  out << YAML::Key << "live" << YAML::Value << YAML::BeginMap
      << YAML::Key << "enabled" << YAML::Value << c.live.enabled
      << YAML::Key << "max_clouds" << YAML::Value << c.live.max_clouds
      << YAML::Key << "end_after_s" << YAML::Value << c.live.end_after_s
      << YAML::Key << "wait_for_data_s" << YAML::Value << c.live.wait_for_data_s
      << YAML::Key << "extrinsic_from_tf" << YAML::Value << c.live.extrinsic_from_tf
      << YAML::Key << "best_effort" << YAML::Value << c.live.best_effort
      << YAML::EndMap;
  out << YAML::Key << "output" << YAML::Value << YAML::BeginMap << YAML::Key << "dir"
      << YAML::Value << c.output_dir << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace cmap::peers
