#include "io/dataset_yaml.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace cmap {

StatusOr<YAML::Node> LoadYamlFile(const std::string& path) {
  if (!std::filesystem::exists(path)) return NotFound(fmt::format("'{}' does not exist", path));
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    return InvalidArgument(fmt::format("{}:{}: malformed YAML: {}", path, e.mark.line + 1, e.msg));
  }
}

YamlMapReader::YamlMapReader(const YAML::Node& node, std::string context, std::string file)
    : node_(node), context_(std::move(context)), file_(std::move(file)) {
  if (!node_.IsMap()) {
    status_ = InvalidArgument(
        fmt::format("{}:{}: {} must be a map of keys", file_, node_.Mark().line + 1, context_));
  }
}

bool YamlMapReader::Has(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

YAML::Node YamlMapReader::Child(const std::string& key, bool required) {
  read_keys_.push_back(key);  // even after an error, so Finish() names only truly unknown keys
  if (!status_.ok()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node child = node_[key];
  if (!child.IsDefined() && required) Fail(key, "is required but missing");
  return child;
}

std::string YamlMapReader::Where(const std::string& key) const {
  const YAML::Node child = node_.IsMap() ? node_[key] : YAML::Node();
  const int line = (child.IsDefined() ? child.Mark().line : node_.Mark().line) + 1;
  const std::string path = context_.empty() ? key : context_ + "." + key;
  return fmt::format("{}:{}: {}", file_, line, path);
}

void YamlMapReader::Fail(const std::string& key, const std::string& message) {
  if (status_.ok()) status_ = InvalidArgument(fmt::format("{} {}", Where(key), message));
}

Status YamlMapReader::Finish() const {
  // An unknown key first: a misspelt key also makes its intended key "missing", and the
  // misspelling is the message that helps.
  if (!node_.IsMap()) return status_;
  for (const auto& entry : node_) {
    if (!entry.first.IsScalar()) {  // as<std::string>() would throw on a list or map as key
      return InvalidArgument(fmt::format("{}:{}: a key in {} is a list or map, not a name", file_,
                                         entry.first.Mark().line + 1, context_.empty() ? "the top level" : context_));
    }
    const std::string key = entry.first.Scalar();
    if (std::find(read_keys_.begin(), read_keys_.end(), key) == read_keys_.end()) {
      return InvalidArgument(fmt::format("{}:{}: unknown key '{}' in {}", file_,
                                         entry.first.Mark().line + 1, key,
                                         context_.empty() ? "the top level" : context_));
    }
  }
  return status_;
}

Status ReadPose(const YAML::Node& node, const std::string& context, const std::string& file,
                Pose3* pose) {
  YamlMapReader r(node, context, file);
  std::vector<double> t, q;
  r.Required("translation_m", &t).Required("rotation_xyzw", &q);
  CMAP_RETURN_IF_ERROR(r.Finish());
  if (t.size() != 3 || q.size() != 4) {
    return InvalidArgument(
        fmt::format("{} needs 3 translation and 4 quaternion values", r.Where("translation_m")));
  }
  const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
  if (!std::isfinite(rotation.norm()) || std::abs(rotation.norm() - 1.0) > 1e-3) {
    return InvalidArgument(fmt::format("{} is not a unit quaternion", r.Where("rotation_xyzw")));
  }
  *pose = Pose3(rotation.normalized(), Eigen::Vector3d(t[0], t[1], t[2]));
  return Status::Ok();
}

void EmitPose(YAML::Emitter& out, const Pose3& pose) {
  const auto& t = pose.translation;
  const auto& q = pose.rotation;
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow
      << std::vector<double>{t.x(), t.y(), t.z()};
  out << YAML::Key << "rotation_xyzw" << YAML::Value << YAML::Flow
      << std::vector<double>{q.x(), q.y(), q.z(), q.w()};
  out << YAML::EndMap;
}

}  // namespace cmap
