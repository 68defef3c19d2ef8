// LoadPeerState (peers/peer/peer_state.h) on an arbitrary file: a refusal is a Status naming
// the file, never a JSON exception or a numeric conversion out of range; an accepted state
// rebuilt its subgraph through PoseGraph's checks, so its ids are in the key range, every pose
// is its robot's and valid, every separator joins one own vertex to another robot's, and its
// publisher is one of its two robots.
#include "fuzz_support.h"
#include "graph/information.h"
#include "peers/peer/peer_state.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::filesystem::path path = fuzz::Scratch::Dir() / "state.json";
  fuzz::WriteFile(path, fuzz::AsString(data, size));
  const StatusOr<peers::PeerState> read = peers::LoadPeerState(path.string());
  if (!read.ok()) return 0;
  const RobotSubgraph& sub = read->problem;
  CMAP_FUZZ_CHECK(sub.robot >= 0 && sub.robot < kMaxRobots);
  for (const RobotId r : read->team) CMAP_FUZZ_CHECK(r >= 0 && r < kMaxRobots);
  CMAP_FUZZ_CHECK(std::size_t(peers::NumReceivedSeparators(*read)) <= sub.separators.size());
  for (const auto& [key, pose] : sub.inner.poses()) {
    CMAP_FUZZ_CHECK(KeyRobot(key) == sub.robot && ValidatePose(pose).ok());
  }
  for (const PoseConstraint& c : sub.separators) {
    CMAP_FUZZ_CHECK(ValidatePose(c.T_from_to).ok() && CheckInformation(c.information).ok());
    CMAP_FUZZ_CHECK(sub.inner.HasPose(c.from) != sub.inner.HasPose(c.to));
    const auto far = KeyRobot(sub.inner.HasPose(c.from) ? c.to : c.from);
    CMAP_FUZZ_CHECK(far && *far != sub.robot);
    const RobotId publisher = peers::ProvenanceOf(*read, c).publisher;
    CMAP_FUZZ_CHECK(publisher == sub.robot || publisher == *far);
  }
  return 0;
}
