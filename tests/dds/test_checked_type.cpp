// The types every reader registers (dds/topics.hpp CheckedType): a sample that does not
// deserialize is refused, never thrown through Fast DDS into the reading process.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "dds/topics.hpp"
#include "idl/commandPubSubTypes.h"

namespace afsd::dds {
namespace {

using eprosima::fastrtps::rtps::SerializedPayload_t;

SerializedPayload_t payload_of(const std::vector<unsigned char>& bytes) {
  SerializedPayload_t p(static_cast<std::uint32_t>(bytes.size()));
  std::memcpy(p.data, bytes.data(), bytes.size());
  p.length = static_cast<std::uint32_t>(bytes.size());
  return p;
}

// tests/fuzz/fuzz_command's first crash: encapsulation 0x0101, which fastcdr's read_encapsulation
// answers with BadParamException, past the generated deserialize().
TEST(CheckedType, SampleWithAnotherEncapsulationIsRefusedNotThrown) {
  CheckedType<msg::FeederCommandPubSubType> type;
  SerializedPayload_t bad = payload_of({0x01, 0x01, 0x00, 0x00, 1, 0, 0, 0, 0, 0, 0, 0});
  msg::FeederCommand command;
  bool ok = true;
  EXPECT_NO_THROW(ok = type.deserialize(&bad, &command));
  EXPECT_FALSE(ok);
}

TEST(CheckedType, TruncatedSampleIsRefused) {
  CheckedType<msg::FeederCommandPubSubType> type;
  SerializedPayload_t cut = payload_of({0x00, 0x01, 0x00, 0x00, 1, 0});
  msg::FeederCommand command;
  EXPECT_FALSE(type.deserialize(&cut, &command));
}

TEST(CheckedType, GoodSampleStillRoundTrips) {
  CheckedType<msg::FeederCommandPubSubType> type;
  msg::FeederCommand sent;
  sent.command_id(42);
  sent.sender("afsd-cmd@rig:1");
  sent.kind(msg::COMMAND_SET_GAP);
  sent.gap_mm(4.5);
  SerializedPayload_t p(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&sent, &p));
  msg::FeederCommand received;
  ASSERT_TRUE(type.deserialize(&p, &received));
  EXPECT_EQ(received.command_id(), 42u);
  EXPECT_EQ(received.sender(), "afsd-cmd@rig:1");
  EXPECT_EQ(received.kind(), msg::COMMAND_SET_GAP);
  EXPECT_DOUBLE_EQ(received.gap_mm(), 4.5);
}

}  // namespace
}  // namespace afsd::dds
