// What a peer's graph is built from, as one string: a persisted state
// records it, and a peer refuses to resume a state built from other data
// (another folder, a changed file, another front-end configuration), which
// would otherwise mix two graphs silently.
//
// The fingerprint hashes contents, not paths, so a dataset copied or moved
// elsewhere still matches: for a g2o team every <id>.g2o of the folder (the
// team is every file there); for a recording, dataset.yaml, the robot's
// odometry and the front end's configuration file.
#pragma once

#include <string>

#include "common/status.h"
#include "peers/peer/peer_config.h"

namespace cmap::peers {

// "g2o <hex>" or "recording <robot> <hex>" (FNV-1a, 64 bits); fails when a
// file cannot be read.
StatusOr<std::string> DataFingerprint(const PeerConfig& config);

}  // namespace cmap::peers
