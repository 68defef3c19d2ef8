// ParseTum (io/trajectory_io.h) on arbitrary text: a refusal is a Status; an accepted
// trajectory holds only finite stamps and poses with unit quaternions.
#include <cmath>

#include "fuzz_support.h"
#include "io/trajectory_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const StatusOr<Trajectory> read = ParseTum(fuzz::AsString(data, size), "fuzz");
  if (!read.ok()) return 0;
  for (const StampedPose& p : *read) {
    CMAP_FUZZ_CHECK(std::isfinite(p.stamp_s));
    CMAP_FUZZ_CHECK(p.T_world_body.translation.allFinite());
    CMAP_FUZZ_CHECK(std::abs(p.T_world_body.rotation.norm() - 1.0) < 1e-9);
  }
  return 0;
}
