// Vertex stamps on disk: which instant of its robot's recording each vertex
// of a graph stands for, beside the graph itself (a g2o file has no stamps).
//
// CSV with the header "key,stamp_s": the whole 64-bit vertex key (robot in
// its top byte, graph/key.h) and the stamp in seconds on the robot's clock,
// one line per vertex. The reader names the file and line of a malformed
// line or a repeated key; nothing half-read is returned.
#pragma once

#include <map>
#include <string>

#include "common/status.h"
#include "graph/key.h"

namespace cmap {

// The name a peer gives the file in its output folder, beside estimate.g2o.
inline constexpr const char* kVertexStampsFile = "vertex_stamps.csv";

Status WriteKeyStamps(const std::string& path, const std::map<Key, double>& stamps);
StatusOr<std::map<Key, double>> ReadKeyStamps(const std::string& path);

}  // namespace cmap
