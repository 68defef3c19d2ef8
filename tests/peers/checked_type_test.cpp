// CheckedType turns every exception of a generated type's deserialize into a refusal
// (issue 18: a bad encapsulation byte terminated the peer from DataReader::take).
#include "peers/dds/checked_type.h"

#include <gtest/gtest.h>

#include <cstring>
#include <exception>

#include "ConsensusPubSubTypes.h"

namespace cmap::peers {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

// A RotationEstimates payload whose encapsulation names no CDR representation (0x21).
SerializedPayload_t BadEncapsulation() {
  SerializedPayload_t payload(32);
  std::memset(payload.data, 0, 32);
  payload.data[1] = 0x21;
  payload.length = 32;
  return payload;
}

TEST(CheckedType, TheGeneratedTypeThrowsOnABadEncapsulation) {
  // The reason for CheckedType: if this stops throwing, Fast DDS fixed it.
  SerializedPayload_t payload = BadEncapsulation();
  idl::RotationEstimates sample;
  idl::RotationEstimatesPubSubType raw;
  EXPECT_THROW(raw.deserialize(&payload, &sample), std::exception);
}

TEST(CheckedType, ABadEncapsulationIsRefusedNotThrown) {
  SerializedPayload_t payload = BadEncapsulation();
  idl::RotationEstimates sample;
  CheckedType<idl::RotationEstimatesPubSubType> checked;
  bool accepted = true;
  EXPECT_NO_THROW(accepted = checked.deserialize(&payload, &sample));
  EXPECT_FALSE(accepted);
}

TEST(CheckedType, AValidSampleStillDeserialises) {
  CheckedType<idl::RotationEstimatesPubSubType> checked;
  idl::RotationEstimates sent;
  sent.sender(2);
  sent.keys({7, 8});
  SerializedPayload_t payload(checked.getSerializedSizeProvider(&sent)());
  ASSERT_TRUE(checked.serialize(&sent, &payload));
  idl::RotationEstimates received;
  ASSERT_TRUE(checked.deserialize(&payload, &received));
  EXPECT_EQ(received.sender(), 2);
  EXPECT_EQ(received.keys(), sent.keys());
  EXPECT_EQ(checked.getName(), std::string(idl::RotationEstimatesPubSubType().getName()));
}

}  // namespace
}  // namespace cmap::peers
