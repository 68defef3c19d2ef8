// The generated types' deserialisation, made total. Internal to peers/dds.
//
// Fast DDS 2.9's fastddsgen PubSubType::deserialize catches only fastcdr's
// NotEnoughMemoryException. Any other exception from the bytes of a sample
// (BadParamException for an unknown encapsulation byte, std::bad_alloc or
// std::length_error for a claimed sequence size) leaves DataReader::take and
// terminates the peer: one malformed sample from anyone on the domain was
// enough. CheckedType refuses such a sample instead (deserialize returns
// false, and Fast DDS drops it), like a truncated one.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <exception>

namespace cmap::peers {

// PubSubType with a deserialize that never throws; everything else as the
// generated type. Stateless, thread-safe as the generated type is.
template <typename PubSubType>
class CheckedType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSubType::deserialize(payload, data);
    } catch (const std::exception&) {  // fastcdr's exceptions derive from std::exception
      return false;
    }
  }
};

}  // namespace cmap::peers
