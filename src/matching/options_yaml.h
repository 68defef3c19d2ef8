// MatchingOptions from and to YAML.
//
// The file has one mapping per stage, named as the MatchingOptions members
// (preprocess, keypoints, descriptors, landmarks, correspondences, ransac,
// icp, constraint) plus the top-level scalar random_seed; each key is the
// field's name. Keys that are absent keep their defaults from options.h. A key
// or section nothing reads is an error naming it, as is a value of the wrong
// type; the parsed options must pass MatchingOptions::IsValid.
// keypoints.detector takes "harris3d" or "iss3d".
#pragma once

#include <string>

#include "common/status.h"
#include "matching/options.h"

namespace cmap::matching {

// `source` names the text in error messages (a path, or "<string>").
StatusOr<MatchingOptions> ParseMatchingOptions(const std::string& yaml_text,
                                               const std::string& source = "<string>");
// NOT_FOUND / IO_ERROR when the file cannot be read, otherwise as above.
StatusOr<MatchingOptions> LoadMatchingOptions(const std::string& path);

// Every field, in the same layout ParseMatchingOptions reads: the effective
// configuration, for --print-config and for writing configs/matching/.
std::string MatchingOptionsToYaml(const MatchingOptions& options);

}  // namespace cmap::matching
