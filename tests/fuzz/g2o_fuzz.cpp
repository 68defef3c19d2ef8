// ParseG2o (io/g2o_io.h) on arbitrary text, strict and repairing: a refusal is a Status, and
// an accepted graph holds only finite unit-quaternion poses and positive definite information.
#include "fuzz_support.h"
#include "graph/information.h"
#include "io/g2o_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace cmap;
  const std::string text = fuzz::AsString(data, size);
  for (const InformationPolicy policy : {InformationPolicy::kStrict, InformationPolicy::kRepair}) {
    G2oReadOptions options;
    options.information = policy;
    options.skip_unknown_lines = policy == InformationPolicy::kRepair;
    const StatusOr<G2oReadResult> read = ParseG2o(text, "fuzz", options);
    if (!read.ok()) {
      CMAP_FUZZ_CHECK(!read.status().message().empty());
      continue;
    }
    for (const auto& [key, pose] : read->graph.poses()) CMAP_FUZZ_CHECK(ValidatePose(pose).ok());
    for (const PoseConstraint& c : read->graph.constraints()) {
      CMAP_FUZZ_CHECK(ValidatePose(c.T_from_to).ok());
      CMAP_FUZZ_CHECK(CheckInformation(c.information).ok());
    }
  }
  return 0;
}
