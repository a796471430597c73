#include "drivers/canopen/pdo.hpp"

namespace afsd::canopen {

std::uint8_t PdoMapping::byte_length() const {
  unsigned bits = 0;
  for (std::uint8_t i = 0; i < count; ++i) bits += entries[i].bits;
  return static_cast<std::uint8_t>((bits + 7) / 8);
}

bool PdoMapping::add(std::uint16_t index, std::uint8_t sub, std::uint8_t bits) {
  if (count >= entries.size() || (bits != 8 && bits != 16 && bits != 32)) return false;
  if (byte_length() * 8u + bits > 64u) return false;
  entries[count++] = PdoEntry{index, sub, bits};
  return true;
}

void append_pdo_configuration(NodeId node, const PdoMapping& m, std::vector<SdoWrite>& out) {
  const std::uint32_t cob = m.cob_id(node);
  out.push_back({m.communication_index(), 1, cob | kCobIdInvalid, 4});
  if (!m.enabled) return;
  out.push_back({m.mapping_index(), 0, 0, 1});
  for (std::uint8_t i = 0; i < m.count; ++i) {
    out.push_back({m.mapping_index(), static_cast<std::uint8_t>(i + 1), m.entries[i].mapping_value(), 4});
  }
  out.push_back({m.mapping_index(), 0, m.count, 1});
  out.push_back({m.communication_index(), 2, m.transmission_type, 1});
  out.push_back({m.communication_index(), 1, cob, 4});
}

void pack_pdo(const PdoMapping& m, const std::uint32_t* values, can::Frame& frame, NodeId node) {
  frame.id = m.cob_id(node);
  frame.extended = false;
  frame.rtr = false;
  frame.len = m.byte_length();
  frame.data.fill(0);
  unsigned byte = 0;
  for (std::uint8_t i = 0; i < m.count; ++i) {
    for (unsigned b = 0; b < m.entries[i].bits / 8u; ++b) {
      frame.data[byte++] = static_cast<std::uint8_t>(values[i] >> (8 * b));
    }
  }
}

bool unpack_pdo(const PdoMapping& m, const can::Frame& frame, std::uint32_t* values) {
  if (frame.len != m.byte_length()) return false;
  unsigned byte = 0;
  for (std::uint8_t i = 0; i < m.count; ++i) {
    std::uint32_t v = 0;
    for (unsigned b = 0; b < m.entries[i].bits / 8u; ++b)
      v |= static_cast<std::uint32_t>(frame.data[byte++]) << (8 * b);
    values[i] = v;
  }
  return true;
}

}  // namespace afsd::canopen
