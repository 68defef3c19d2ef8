#include "matching/options_yaml.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>
#include <utility>
#include <variant>
#include <vector>

namespace cmap::matching {
namespace {

using Target = std::variant<double*, int*, bool*, std::uint64_t*, KeypointDetector*>;
struct Field {
  const char* key;
  Target target;
};
struct Section {
  const char* name;
  std::vector<Field> fields;
};

// The one table that ties YAML keys to fields, used for reading and writing.
std::vector<Section> Bind(MatchingOptions& o) {
  auto& p = o.preprocess;
  auto& k = o.keypoints;
  auto& d = o.descriptors;
  auto& l = o.landmarks;
  auto& c = o.correspondences;
  auto& r = o.ransac;
  auto& i = o.icp;
  auto& g = o.constraint;
  return {
      {"preprocess",
       {{"min_range_m", &p.min_range_m},
        {"max_range_m", &p.max_range_m},
        {"voxel_size_m", &p.voxel_size_m},
        {"normal_radius_m", &p.normal_radius_m},
        {"min_normal_neighbors", &p.min_normal_neighbors},
        {"min_normal_planarity", &p.min_normal_planarity},
        {"min_points", &p.min_points}}},
      {"keypoints",
       {{"detector", &k.detector},
        {"harris_radius_m", &k.harris_radius_m},
        {"harris_threshold", &k.harris_threshold},
        {"iss_salient_radius_m", &k.iss_salient_radius_m},
        {"iss_non_max_radius_m", &k.iss_non_max_radius_m},
        {"iss_gamma_21", &k.iss_gamma_21},
        {"iss_gamma_32", &k.iss_gamma_32},
        {"iss_min_neighbors", &k.iss_min_neighbors},
        {"max_keypoints", &k.max_keypoints},
        {"min_keypoints", &k.min_keypoints}}},
      {"descriptors", {{"fpfh_radius_m", &d.fpfh_radius_m}, {"shot_radius_m", &d.shot_radius_m}}},
      {"landmarks",
       {{"dedup_radius_m", &l.dedup_radius_m},
        {"dedup_max_descriptor_distance", &l.dedup_max_descriptor_distance},
        {"index_cell_size_m", &l.index_cell_size_m}}},
      {"correspondences",
       {{"window_radius_m", &c.window_radius_m},
        {"prior_radius_m", &c.prior_radius_m},
        {"mutual_check", &c.mutual_check},
        {"max_descriptor_distance", &c.max_descriptor_distance},
        {"min_correspondences", &c.min_correspondences}}},
      {"ransac",
       {{"max_iterations", &r.max_iterations},
        {"inlier_threshold_m", &r.inlier_threshold_m},
        {"edge_length_tolerance", &r.edge_length_tolerance},
        {"confidence", &r.confidence},
        {"min_inliers", &r.min_inliers}}},
      {"icp",
       {{"source_voxel_size_m", &i.source_voxel_size_m},
        {"max_correspondence_distance_m", &i.max_correspondence_distance_m},
        {"final_correspondence_distance_m", &i.final_correspondence_distance_m},
        {"cauchy_scale_m", &i.cauchy_scale_m},
        {"max_iterations", &i.max_iterations},
        {"convergence_translation_m", &i.convergence_translation_m},
        {"convergence_rotation_rad", &i.convergence_rotation_rad}}},
      {"constraint",
       {{"min_icp_inliers", &g.min_icp_inliers},
        {"min_overlap", &g.min_overlap},
        {"max_fitness_rmse_m", &g.max_fitness_rmse_m},
        {"min_sigma_m", &g.min_sigma_m},
        {"information_scale", &g.information_scale},
        {"min_eigenvalue_ratio", &g.min_eigenvalue_ratio},
        {"min_keypoint_inliers", &g.min_keypoint_inliers},
        {"max_keypoint_rmse_m", &g.max_keypoint_rmse_m}}},
  };
}

Status ReadDetector(const YAML::Node& node, KeypointDetector* out) {
  const std::string name = node.as<std::string>();
  for (KeypointDetector d : {KeypointDetector::kHarris3d, KeypointDetector::kIss3d}) {
    if (name == KeypointDetectorName(d)) {
      *out = d;
      return Status::Ok();
    }
  }
  return InvalidArgument("unknown detector '" + name + "' (harris3d or iss3d)");
}

// yaml-cpp throws on a type mismatch; the exception stays inside this function.
Status ReadValue(const YAML::Node& node, const Target& target) {
  try {
    if (auto* d = std::get_if<double*>(&target)) **d = node.as<double>();
    if (auto* i = std::get_if<int*>(&target)) **i = node.as<int>();
    if (auto* b = std::get_if<bool*>(&target)) **b = node.as<bool>();
    if (auto* u = std::get_if<std::uint64_t*>(&target)) **u = node.as<std::uint64_t>();
    if (auto* k = std::get_if<KeypointDetector*>(&target)) return ReadDetector(node, *k);
  } catch (const YAML::Exception&) {
    return InvalidArgument("cannot read value '" + YAML::Dump(node) + "'");
  }
  return Status::Ok();
}

Status ReadSection(const YAML::Node& node, const Section& section, const std::string& source) {
  const std::string prefix = source + ": " + section.name;
  if (!node.IsMap()) return InvalidArgument(prefix + " must be a mapping");
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const Field* field = nullptr;
    for (const Field& f : section.fields) {
      if (key == f.key) field = &f;
    }
    if (field == nullptr) return InvalidArgument(prefix + "." + key + ": unknown key");
    const Status s = ReadValue(entry.second, field->target);
    if (!s.ok()) return InvalidArgument(prefix + "." + key + ": " + s.message());
  }
  return Status::Ok();
}

Status ReadRoot(const YAML::Node& root, MatchingOptions* options, const std::string& source) {
  if (root.IsNull()) return Status::Ok();  // an empty file means all defaults
  if (!root.IsMap()) return InvalidArgument(source + ": top level must be a mapping");
  const std::vector<Section> sections = Bind(*options);
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    if (key == "random_seed") {
      const Status s = ReadValue(entry.second, &options->random_seed);
      if (!s.ok()) return InvalidArgument(source + ": random_seed: " + s.message());
      continue;
    }
    const Section* section = nullptr;
    for (const Section& candidate : sections) {
      if (key == candidate.name) section = &candidate;
    }
    if (section == nullptr) return InvalidArgument(source + ": " + key + ": unknown section");
    CMAP_RETURN_IF_ERROR(ReadSection(entry.second, *section, source));
  }
  return Status::Ok();
}

void EmitValue(YAML::Emitter& out, const Target& target) {
  if (auto* d = std::get_if<double*>(&target)) out << **d;
  if (auto* i = std::get_if<int*>(&target)) out << **i;
  if (auto* b = std::get_if<bool*>(&target)) out << **b;
  if (auto* u = std::get_if<std::uint64_t*>(&target)) out << **u;
  if (auto* k = std::get_if<KeypointDetector*>(&target)) out << KeypointDetectorName(**k);
}

}  // namespace

StatusOr<MatchingOptions> ParseMatchingOptions(const std::string& yaml_text,
                                               const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(source + ": YAML syntax error: " + e.what());
  }
  MatchingOptions options;
  CMAP_RETURN_IF_ERROR(ReadRoot(root, &options, source));
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(source + ": " + why);
  return options;
}

StatusOr<MatchingOptions> LoadMatchingOptions(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open matching options file " + path);
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return IoError("cannot read " + path);
  return ParseMatchingOptions(text.str(), path);
}

std::string MatchingOptionsToYaml(const MatchingOptions& options) {
  MatchingOptions copy = options;
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap;
  for (const Section& section : Bind(copy)) {
    out << YAML::Key << section.name << YAML::Value << YAML::BeginMap;
    for (const Field& field : section.fields) {
      out << YAML::Key << field.key << YAML::Value;
      EmitValue(out, field.target);
    }
    out << YAML::EndMap;
  }
  out << YAML::Key << "random_seed" << YAML::Value << copy.random_seed;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace cmap::matching
