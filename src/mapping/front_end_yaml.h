// FrontEndOptions from YAML (configs/mapping/*.yaml).
//
// Top-level keys are the FrontEndOptions fields by name, plus `matching`:
// either a path to a matching options file (configs/matching/*.yaml, relative
// to the working directory) or an inline mapping in that file's layout
// (matching/options_yaml.h). Absent keys keep the defaults of
// robot_front_end.h; a key nothing reads, a value of the wrong type, or
// options that fail FrontEndOptions::IsValid are errors naming the key and
// the source.
#pragma once

#include <string>

#include "common/status.h"
#include "mapping/robot_front_end.h"

namespace cmap::mapping {

StatusOr<FrontEndOptions> ParseFrontEndOptions(const std::string& yaml_text,
                                               const std::string& source = "<string>");
StatusOr<FrontEndOptions> LoadFrontEndOptions(const std::string& path);
// Every field (matching inline), in the layout ParseFrontEndOptions reads.
std::string FrontEndOptionsToYaml(const FrontEndOptions& options);

}  // namespace cmap::mapping
