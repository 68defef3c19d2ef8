// The DDS sample handlers' path for bytes from the wire: the first input byte picks a topic
// type, the rest is its serialised payload (CDR with the 4-byte encapsulation), deserialised by
// the generated PubSubType inside peers::CheckedType (as a Channel's DataReader does), then
// converted and validated by peers/dds/conversions.h's FromIdl. Deserialisation may refuse
// (false); FromIdl must return an error or a value, never throw, assert or read out of bounds;
// an accepted value converts back with ToIdl.
//
// With CMAP_FUZZ_WRITE_SEEDS=DIR, the first call writes one seed per type into DIR (a
// default-constructed sample, serialised): how corpus/dds_samples was made.
#include <cstdlib>
#include <cstring>
#include <type_traits>
#include <functional>
#include <vector>

#include "ConsensusPubSubTypes.h"
#include "MappingPubSubTypes.h"
#include "fuzz_support.h"
#include "peers/dds/checked_type.h"
#include "peers/dds/conversions.h"

namespace {

using namespace cmap;
using eprosima::fastrtps::rtps::SerializedPayload_t;

peers::ValidationContext Context() {
  peers::ValidationContext c;
  c.self = 0;
  c.known_robots = {0, 1, 2};
  c.chunk_limits.max_points = 4096;
  c.max_trajectory_keys = 1024;
  return c;
}

struct Handler {
  std::function<void(SerializedPayload_t*)> handle;  // deserialise, FromIdl, check
  std::function<std::string()> seed;                 // a default sample, serialised
};

template <typename PubSubType, typename Sample>
Handler MakeHandler() {
  Handler h;
  h.handle = [](SerializedPayload_t* payload) {
    peers::CheckedType<PubSubType> type;  // what Channel registers
    Sample sample;
    if (!type.deserialize(payload, &sample)) return;
    const auto plain = peers::FromIdl(sample, Context());
    if (!plain.ok()) {
      CMAP_FUZZ_CHECK(!plain.status().message().empty());
      return;
    }
    if constexpr (std::is_same_v<Sample, idl::SeparatorConstraint> || std::is_same_v<Sample, idl::Sighting> ||
                  std::is_same_v<Sample, idl::LandmarkSummary> || std::is_same_v<Sample, idl::MapChunk> ||
                  std::is_same_v<Sample, idl::MapTrajectory> || std::is_same_v<Sample, idl::OdometryChain>) {
      (void)peers::ToIdl(*plain);
    } else {
      (void)peers::ToIdl(*plain, 1);
    }
  };
  h.seed = [] {
    PubSubType type;
    Sample sample;
    SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
    if (!type.serialize(&sample, &payload)) std::abort();
    return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
  };
  return h;
}

const std::vector<Handler>& Handlers() {
  static const std::vector<Handler> handlers = {
      MakeHandler<idl::RotationEstimatesPubSubType, idl::RotationEstimates>(),
      MakeHandler<idl::PoseUpdatesPubSubType, idl::PoseUpdates>(),
      MakeHandler<idl::PoseEstimatesPubSubType, idl::PoseEstimates>(),
      MakeHandler<idl::PeerStatusPubSubType, idl::PeerStatus>(),
      MakeHandler<idl::CoarseContributionsPubSubType, idl::CoarseContributions>(),
      MakeHandler<idl::SeparatorConstraintPubSubType, idl::SeparatorConstraint>(),
      MakeHandler<idl::SightingPubSubType, idl::Sighting>(),
      MakeHandler<idl::LandmarkSummaryPubSubType, idl::LandmarkSummary>(),
      MakeHandler<idl::MapChunkPubSubType, idl::MapChunk>(),
      MakeHandler<idl::MapTrajectoryPubSubType, idl::MapTrajectory>(),
      MakeHandler<idl::OdometryChainPubSubType, idl::OdometryChain>(),
  };
  return handlers;
}

void WriteSeedsOnce() {
  static bool written = false;
  const char* dir = std::getenv("CMAP_FUZZ_WRITE_SEEDS");
  if (written || dir == nullptr) return;
  written = true;
  for (std::size_t i = 0; i < Handlers().size(); ++i) {
    fuzz::WriteFile(std::filesystem::path(dir) / ("type_" + std::to_string(i)),
                    std::string(1, static_cast<char>(i)) + Handlers()[i].seed());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  WriteSeedsOnce();
  if (size < 1) return 0;
  const Handler& handler = Handlers()[data[0] % Handlers().size()];
  SerializedPayload_t payload(static_cast<std::uint32_t>(size - 1));
  if (size > 1) std::memcpy(payload.data, data + 1, size - 1);
  payload.length = static_cast<std::uint32_t>(size - 1);
  handler.handle(&payload);
  return 0;
}
