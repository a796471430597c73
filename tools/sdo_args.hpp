// The arguments of afsd-cmd's commissioning commands (docs/cli.md, afsd-cmd sdo / nmt), checked
// before anything goes on DDS: a bad one is an ArgumentError naming the argument and what is allowed
// (afsd-cmd exits 2).
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "dds/samples.hpp"

namespace afsd::tools {

class ArgumentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SdoObject {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  bool parameter = false;  // given as Delta's Px-yy
};

// NODE: a CANopen node ID, 1 .. 127.
std::uint16_t parse_node(std::string_view text);
// INDEX[:SUB]: 0x6060, 6060h or Delta's P1-01 (sub 0 only); SUB decimal or hex (0x01, 01h), 0 .. 255.
SdoObject parse_sdo_object(std::string_view text);
// --type: u8, u16, u32, i8, i16, i32.
dds::SdoType parse_sdo_type(std::string_view text);
// VALUE: decimal (signed for the signed types) or hex (0x..., ...h), within the type's range.
std::int64_t parse_sdo_value(std::string_view text, dds::SdoType type);

// A read's answer for a person: "0x2101:0 (P1-01) = 12 (0x000C, u16)", or the text of a string.
std::string sdo_value_text(const SdoObject& object, dds::SdoType type, std::uint32_t raw, std::int64_t value,
                           std::uint32_t size, std::string_view text);

}  // namespace afsd::tools
