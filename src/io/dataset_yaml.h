// Strict YAML reading for the dataset format (dataset.yaml, calib.yaml), reused by the
// simulation's scenario files: every key must be read by someone, so a misspelt or stale key
// is an error ("lunar_x.yaml:12: unknown key 'max_rang_m' in robots[0].sensor") instead of a
// silently ignored setting.
//
// Internal to cmap_dataset and cmap_simulation; not part of the dataset reader's API.
// Not thread-safe per reader object; distinct objects are independent.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap {

// Loads a YAML file; NotFound / InvalidArgument (with file and line) on failure.
StatusOr<YAML::Node> LoadYamlFile(const std::string& path);

// Reads the keys of one YAML map. The first error (wrong type, missing required key, node
// not a map) is kept and later reads become no-ops; Finish() also reports the first key
// nothing asked for. `context` names the map in messages ("robots[1].sensor").
class YamlMapReader {
 public:
  YamlMapReader(const YAML::Node& node, std::string context, std::string file);

  bool Has(const std::string& key) const;
  // Reads `key` into `out`; a missing key is an error.
  template <typename T>
  YamlMapReader& Required(const std::string& key, T* out) {
    return Read(key, out, /*required=*/true);
  }
  // Reads `key` into `out` when present; `out` keeps its default otherwise.
  template <typename T>
  YamlMapReader& Optional(const std::string& key, T* out) {
    return Read(key, out, /*required=*/false);
  }
  // The child node under `key` (marked as read); an undefined node when absent, and an error
  // if `required`.
  YAML::Node Child(const std::string& key, bool required);
  // Records an error found by the caller while interpreting a value of `key`.
  void Fail(const std::string& key, const std::string& message);
  // "file:line: context.key" for messages about `key`.
  std::string Where(const std::string& key) const;
  const std::string& context() const { return context_; }
  const std::string& file() const { return file_; }

  // The first error recorded so far (unknown keys are only checked by Finish()).
  const Status& status() const { return status_; }
  // An error naming the first unknown key (or a key that is a list or map, not a name), else
  // the first error, else OK.
  Status Finish() const;

 private:
  template <typename T>
  YamlMapReader& Read(const std::string& key, T* out, bool required) {
    const YAML::Node child = Child(key, required);
    if (!status_.ok() || !child.IsDefined()) return *this;
    try {
      *out = child.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, "has the wrong type or form");
    }
    return *this;
  }

  YAML::Node node_;
  std::string context_;
  std::string file_;
  std::vector<std::string> read_keys_;
  Status status_;
};

// A pose as {translation_m: [x, y, z], rotation_xyzw: [x, y, z, w]}; the quaternion must
// have unit norm within 1e-3 and is renormalised.
Status ReadPose(const YAML::Node& node, const std::string& context, const std::string& file,
                Pose3* pose);
void EmitPose(YAML::Emitter& out, const Pose3& pose);

}  // namespace cmap
