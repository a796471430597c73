// PDO mappings: the SDO writes that configure one on a slave (CiA 301 section 7.5.2.35-38: disable,
// clear, map, set transmission type, enable) and packing/unpacking of its mapped values.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "drivers/canopen/protocol.hpp"

namespace afsd::canopen {

struct PdoEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint8_t bits = 0;  // 8, 16 or 32
  // The 32-bit mapping value written to 0x16xx / 0x1Axx: index << 16 | sub << 8 | bits.
  std::uint32_t mapping_value() const { return static_cast<std::uint32_t>(index) << 16 | sub << 8 | bits; }
};

enum class PdoDirection : std::uint8_t { kReceive, kTransmit };  // seen from the slave: RPDO / TPDO

inline constexpr std::uint8_t kSyncAcyclic = 0x00;  // sent on the SYNC after a change
inline constexpr std::uint8_t kSyncEveryCycle = 0x01;
inline constexpr std::uint8_t kEventDriven = 0xFF;

struct PdoMapping {
  PdoDirection direction = PdoDirection::kReceive;
  std::uint8_t number = 1;  // 1..4
  std::uint8_t transmission_type = kSyncEveryCycle;
  std::array<PdoEntry, 8> entries{};
  std::uint8_t count = 0;
  bool enabled = true;  // false: configured as disabled (COB-ID bit 31 set)

  std::uint32_t cob_id(NodeId node) const {
    return (direction == PdoDirection::kReceive ? kRpdoBase : kTpdoBase)[number - 1] + node;
  }
  std::uint16_t communication_index() const {
    return static_cast<std::uint16_t>((direction == PdoDirection::kReceive ? 0x1400 : 0x1800) + number - 1);
  }
  std::uint16_t mapping_index() const {
    return static_cast<std::uint16_t>((direction == PdoDirection::kReceive ? 0x1600 : 0x1A00) + number - 1);
  }
  std::uint8_t byte_length() const;
  // Adds an entry; false when it would not fit into 8 data bytes or 8 entries.
  bool add(std::uint16_t index, std::uint8_t sub, std::uint8_t bits);
};

// One SDO expedited download, as boot scripts list them.
struct SdoWrite {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;
  std::uint8_t size = 4;  // bytes, 1..4
  bool verify = false;    // read back after the write; boot fails unless the drive kept the value
};

inline constexpr std::uint32_t kCobIdInvalid = 0x80000000u;  // bit 31: PDO does not exist / disabled

// Appends the writes that configure `mapping` on `node`: COB-ID with bit 31 (disable), mapping count
// 0, each entry, the count, transmission type, COB-ID without bit 31 (enable, unless disabled).
void append_pdo_configuration(NodeId node, const PdoMapping& mapping, std::vector<SdoWrite>& out);

// Writes/reads mapped values (raw bits, little-endian) to/from a PDO frame's data. `values` holds
// one value per entry; signed values are sign-extended by the caller that knows the type.
void pack_pdo(const PdoMapping& mapping, const std::uint32_t* values, can::Frame& frame, NodeId node);
// False when the frame's length differs from the mapping's: CiA 301 does not process a shorter PDO
// (EMCY 0x8210, length error) and this master drops a longer one too (0x8220, length exceeded),
// since on a bus with junk on it a frame of the wrong length is not the PDO it claims to be.
bool unpack_pdo(const PdoMapping& mapping, const can::Frame& frame, std::uint32_t* values);

}  // namespace afsd::canopen
