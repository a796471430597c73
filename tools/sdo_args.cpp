#include "tools/sdo_args.hpp"

#include <cstdio>
#include <optional>

#include "drivers/asda_a2/asda_a2.hpp"

namespace afsd::tools {

namespace {

// An unsigned number in decimal, or in hex with a 0x prefix or an h suffix (CiA's 6060h).
std::optional<std::uint64_t> unsigned_number(std::string_view text, bool hex_default = false) {
  int base = hex_default ? 16 : 10;
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    text.remove_prefix(2);
    base = 16;
  } else if (text.size() > 1 && (text.back() == 'h' || text.back() == 'H')) {
    text.remove_suffix(1);
    base = 16;
  }
  if (text.empty() || text.size() > 16) return std::nullopt;
  std::uint64_t value = 0;
  for (char c : text) {
    int digit = -1;
    if (c >= '0' && c <= '9') digit = c - '0';
    if (base == 16 && c >= 'a' && c <= 'f') digit = c - 'a' + 10;
    if (base == 16 && c >= 'A' && c <= 'F') digit = c - 'A' + 10;
    if (digit < 0) return std::nullopt;
    value = value * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(digit);
  }
  return value;
}

std::string quoted(std::string_view text) { return "'" + std::string(text) + "'"; }

}  // namespace

std::uint16_t parse_node(std::string_view text) {
  const auto node = unsigned_number(text);
  if (!node || *node < 1 || *node > 127) {
    throw ArgumentError("NODE " + quoted(text) + ": not a CANopen node ID; allowed 1 .. 127");
  }
  return static_cast<std::uint16_t>(*node);
}

SdoObject parse_sdo_object(std::string_view text) {
  const auto colon = text.find(':');
  const std::string_view index_text = text.substr(0, colon);
  SdoObject object;
  const asda_a2::ParameterParse parameter = asda_a2::parse_parameter(index_text);
  if (!parameter.error.empty()) throw ArgumentError("INDEX " + quoted(text) + ": " + parameter.error);
  if (parameter.index) {
    if (colon != std::string_view::npos) {
      throw ArgumentError("INDEX " + quoted(text) + ": an ASD-A2 parameter has sub-index 0 only; give P1-01");
    }
    object.index = *parameter.index;
    object.parameter = true;
    return object;
  }
  const auto index = unsigned_number(index_text, true);
  if (!index || *index < 1 || *index > 0xFFFF) {
    throw ArgumentError("INDEX " + quoted(text) +
                        ": not an object; allowed 0x0001 .. 0xFFFF in hex (0x6060 or 6060h), :SUB 0 .. 255, or an "
                        "ASD-A2 parameter P0-00 .. P7-99");
  }
  object.index = static_cast<std::uint16_t>(*index);
  if (colon != std::string_view::npos) {
    const auto sub = unsigned_number(text.substr(colon + 1));
    if (!sub || *sub > 255) {
      throw ArgumentError("INDEX " + quoted(text) + ": sub-index " + quoted(text.substr(colon + 1)) +
                          " out of range; allowed 0 .. 255 (decimal, or hex 0x.. / ..h)");
    }
    object.sub = static_cast<std::uint8_t>(*sub);
  }
  return object;
}

dds::SdoType parse_sdo_type(std::string_view text) {
  for (const dds::SdoType t : {dds::SdoType::kU8, dds::SdoType::kU16, dds::SdoType::kU32, dds::SdoType::kI8,
                               dds::SdoType::kI16, dds::SdoType::kI32}) {
    if (text == dds::to_string(t)) return t;
  }
  throw ArgumentError("--type " + quoted(text) + ": unknown data type; allowed u8, u16, u32, i8, i16, i32");
}

std::int64_t parse_sdo_value(std::string_view text, dds::SdoType type) {
  const bool negative = !text.empty() && text[0] == '-';
  const auto magnitude = unsigned_number(negative ? text.substr(1) : text);
  const std::int64_t min = dds::sdo_min(type);
  const std::int64_t max = dds::sdo_max(type);
  const std::string range = "allowed " + std::to_string(min) + " .. " + std::to_string(max) + " for " +
                            dds::to_string(type) + " (decimal, or hex 0x.. / ..h)";
  if (!magnitude) throw ArgumentError("VALUE " + quoted(text) + ": not a number; " + range);
  const bool too_big = *magnitude > static_cast<std::uint64_t>(max) + (negative ? 1 : 0);
  const std::int64_t value =
      too_big ? 0 : (negative ? -static_cast<std::int64_t>(*magnitude) : static_cast<std::int64_t>(*magnitude));
  if (too_big || value < min || value > max) throw ArgumentError("VALUE " + quoted(text) + ": out of range; " + range);
  return value;
}

std::string sdo_value_text(const SdoObject& object, dds::SdoType type, std::uint32_t raw, std::int64_t value,
                           std::uint32_t size, std::string_view text) {
  char name[48];
  if (object.parameter) {
    std::snprintf(name, sizeof name, "0x%04X:0 (P%u-%02u)", object.index, (object.index >> 8) & 0xF,
                  object.index & 0xFF);
  } else {
    std::snprintf(name, sizeof name, "0x%04X:%u", object.index, object.sub);
  }
  char line[160];
  if (size > 4) {
    std::snprintf(line, sizeof line, "%s = '%.*s' (%u bytes)", name, static_cast<int>(text.size()), text.data(), size);
    return line;
  }
  const std::uint32_t bytes = size == 0 ? 4 : size;
  const std::uint32_t masked = raw & (bytes >= 4 ? 0xFFFFFFFFu : (1u << (8 * bytes)) - 1u);
  // Without --type the node's bytes say the size, not the sign: shown unsigned.
  const long long shown = type == dds::SdoType::kNone ? static_cast<long long>(masked) : static_cast<long long>(value);
  const std::string type_text = type == dds::SdoType::kNone ? std::to_string(bytes) + " bytes" : dds::to_string(type);
  std::snprintf(line, sizeof line, "%s = %lld (0x%0*X, %s)", name, shown, static_cast<int>(2 * bytes), masked,
                type_text.c_str());
  return line;
}

}  // namespace afsd::tools
