#include "mapping/front_end_yaml.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <sstream>
#include <variant>
#include <vector>

#include "io/dataset_yaml.h"
#include "io/trajectory_io.h"
#include "matching/options_yaml.h"

namespace cmap::mapping {
namespace {

struct Field {
  const char* key;
  std::variant<double*, bool*> target;
};

// The one table that ties YAML keys to fields, for reading and writing.
std::vector<Field> Bind(FrontEndOptions& o) {
  return {{"keyframe_period_s", &o.keyframe_period_s},
          {"keyframe_distance_m", &o.keyframe_distance_m},
          {"keyframe_angle_deg", &o.keyframe_angle_deg},
          {"odometry_max_gap_s", &o.odometry_max_gap_s},
          {"detection_max_offset_s", &o.detection_max_offset_s},
          {"odometry_translation_sigma_per_m", &o.odometry_translation_sigma_per_m},
          {"odometry_min_translation_sigma_m", &o.odometry_min_translation_sigma_m},
          {"odometry_rotation_sigma_per_m", &o.odometry_rotation_sigma_per_m},
          {"odometry_min_rotation_sigma_rad", &o.odometry_min_rotation_sigma_rad},
          {"attitude_prior_sigma_rad", &o.attitude_prior_sigma_rad},
          {"submap_spacing_m", &o.submap_spacing_m},
          {"submap_length_m", &o.submap_length_m},
          {"loop_closures", &o.loop_closures},
          {"loop_min_path_m", &o.loop_min_path_m},
          {"loop_gate_m", &o.loop_gate_m},
          {"loop_gate_fraction", &o.loop_gate_fraction},
          {"loop_gate_rad", &o.loop_gate_rad},
          {"loop_gate_rad_per_m", &o.loop_gate_rad_per_m},
          {"detections", &o.detections},
          {"team_matching", &o.team_matching},
          {"team_gate_m", &o.team_gate_m},
          {"team_gate_rad", &o.team_gate_rad}};
}

std::vector<Field> Bind(ScanOdometryOptions& o) {
  return {{"enabled", &o.enabled},
          {"map_length_m", &o.map_length_m},
          {"information_scale", &o.information_scale},
          {"gate_m", &o.gate_m},
          {"gate_rad", &o.gate_rad}};
}

void Read(YamlMapReader& r, const std::vector<Field>& fields) {
  for (const Field& f : fields) {
    std::visit([&](auto* target) { r.Optional(f.key, target); }, f.target);
  }
}

void Write(const std::vector<Field>& fields, const std::string& indent, std::ostringstream& out) {
  for (const Field& f : fields) {
    out << indent << f.key << ": ";
    if (auto* d = std::get_if<double*>(&f.target)) {
      out << fmt::format("{}", **d) << "\n";
    } else {
      out << (*std::get<bool*>(f.target) ? "true" : "false") << "\n";
    }
  }
}

}  // namespace

StatusOr<FrontEndOptions> ParseFrontEndOptions(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(fmt::format("{}: {}", source, e.what()));
  }
  FrontEndOptions options;
  if (root.IsNull()) return options;
  YamlMapReader r(root, "", source);
  Read(r, Bind(options));
  if (const YAML::Node scan = r.Child("scan_odometry", false); scan.IsDefined() && r.status().ok()) {
    if (!scan.IsMap()) {
      r.Fail("scan_odometry", "must be a map");
    } else {
      YamlMapReader inner(scan, "scan_odometry", source);
      Read(inner, Bind(options.scan_odometry));
      CMAP_RETURN_IF_ERROR(inner.Finish());
    }
  }
  if (const YAML::Node matching_node = r.Child("matching", false); matching_node.IsDefined() && r.status().ok()) {
    auto matching = matching_node.IsScalar()
                        ? matching::LoadMatchingOptions(matching_node.as<std::string>())
                        : matching::ParseMatchingOptions(YAML::Dump(matching_node), source + ": matching");
    if (!matching.ok()) return matching.status();
    options.matching = *matching;
  }
  CMAP_RETURN_IF_ERROR(r.Finish());
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(fmt::format("{}: {}", source, why));
  return options;
}

StatusOr<FrontEndOptions> LoadFrontEndOptions(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseFrontEndOptions(*text, path);
}

std::string FrontEndOptionsToYaml(const FrontEndOptions& options) {
  FrontEndOptions copy = options;
  std::ostringstream out;
  Write(Bind(copy), "", out);
  out << "scan_odometry:\n";
  Write(Bind(copy.scan_odometry), "  ", out);
  out << "matching:\n";
  std::istringstream matching(matching::MatchingOptionsToYaml(options.matching));
  for (std::string line; std::getline(matching, line);) out << "  " << line << "\n";
  return out.str();
}

}  // namespace cmap::mapping
