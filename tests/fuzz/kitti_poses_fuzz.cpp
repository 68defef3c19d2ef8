// ParseKittiPoses (importers/kitti_sequence.h) on arbitrary text: a refusal is a Status; an
// accepted pose has a finite translation and a unit quaternion.
#include <cmath>

#include "fuzz_support.h"
#include "importers/kitti_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const auto read = importers::ParseKittiPoses(fuzz::AsString(data, size), "fuzz");
  if (!read.ok()) return 0;
  for (const Pose3& T : *read) {
    CMAP_FUZZ_CHECK(T.translation.allFinite());
    CMAP_FUZZ_CHECK(std::abs(T.rotation.norm() - 1.0) < 1e-6);
  }
  return 0;
}
