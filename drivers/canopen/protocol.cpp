#include "drivers/canopen/protocol.hpp"

namespace afsd::canopen {

namespace {

can::Frame frame(std::uint32_t id, std::uint8_t len) {
  can::Frame f;
  f.id = id;
  f.len = len;
  return f;
}

void put_u16(can::Frame& f, int at, std::uint16_t v) {
  f.data[at] = static_cast<std::uint8_t>(v);
  f.data[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(can::Frame& f, int at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint16_t get_u16(const can::Frame& f, int at) {
  return static_cast<std::uint16_t>(f.data[at] | (f.data[at + 1] << 8));
}
std::uint32_t get_u32(const can::Frame& f, int at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}

can::Frame sdo_frame(std::uint32_t id, std::uint8_t command, std::uint16_t index, std::uint8_t sub) {
  can::Frame f = frame(id, 8);
  f.data[0] = command;
  put_u16(f, 1, index);
  f.data[3] = sub;
  return f;
}

bool valid_node(std::uint32_t node) { return node >= 1 && node <= kMaxNodeId; }

}  // namespace

const char* to_string(NmtCommand command) {
  switch (command) {
    case NmtCommand::kStart: return "start";
    case NmtCommand::kStop: return "stop";
    case NmtCommand::kEnterPreOperational: return "enter pre-operational";
    case NmtCommand::kResetNode: return "reset node";
    case NmtCommand::kResetCommunication: return "reset communication";
  }
  return "unknown";
}

can::Frame encode_nmt(NmtCommand command, NodeId node) {
  can::Frame f = frame(kNmtCobId, 2);
  f.data[0] = static_cast<std::uint8_t>(command);
  f.data[1] = node;
  return f;
}

std::optional<NmtRequest> decode_nmt(const can::Frame& f) {
  if (f.id != kNmtCobId || f.rtr || f.extended || f.len != 2 || f.data[1] > kMaxNodeId) return std::nullopt;
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82: return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
    default: return std::nullopt;
  }
}

can::Frame encode_sync() { return frame(kSyncCobId, 0); }

const char* to_string(NmtState state) {
  switch (state) {
    case NmtState::kBootUp: return "boot-up";
    case NmtState::kStopped: return "stopped";
    case NmtState::kOperational: return "operational";
    case NmtState::kPreOperational: return "pre-operational";
  }
  return "unknown";
}

can::Frame encode_heartbeat(NodeId node, NmtState state) {
  can::Frame f = frame(kHeartbeatBase + node, 1);
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> decode_heartbeat(const can::Frame& f) {
  if (f.rtr || f.extended || f.len != 1 || f.id <= kHeartbeatBase || !valid_node(f.id - kHeartbeatBase))
    return std::nullopt;
  const std::uint8_t s = f.data[0] & 0x7F;  // bit 7 is the node-guarding toggle
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return std::nullopt;
  return Heartbeat{static_cast<NodeId>(f.id - kHeartbeatBase), static_cast<NmtState>(s)};
}

can::Frame encode_emcy(NodeId node, const Emcy& emcy) {
  can::Frame f = frame(kEmcyBase + node, 8);
  put_u16(f, 0, emcy.code);
  f.data[2] = emcy.error_register;
  for (int i = 0; i < 5; ++i) f.data[3 + i] = emcy.manufacturer[i];
  return f;
}

std::optional<EmcyMessage> decode_emcy(const can::Frame& f) {
  if (f.rtr || f.extended || f.len != 8 || f.id <= kEmcyBase || !valid_node(f.id - kEmcyBase)) return std::nullopt;
  EmcyMessage m{static_cast<NodeId>(f.id - kEmcyBase), {}};
  m.emcy.code = get_u16(f, 0);
  m.emcy.error_register = f.data[2];
  for (int i = 0; i < 5; ++i) m.emcy.manufacturer[i] = f.data[3 + i];
  return m;
}

bool emcy_well_formed(const Emcy& e) {
  constexpr std::uint8_t kGenericError = 0x01;
  constexpr std::uint8_t kReservedBit = 0x40;
  if ((e.error_register & kReservedBit) != 0) return false;
  if (e.code == 0x0000) return true;
  if ((e.error_register & kGenericError) == 0) return false;
  const unsigned high = e.code >> 12;
  if (high == 0x0 || (high >= 0xA && high <= 0xE)) return false;
  return high != 0xF || (e.code >> 8) == 0xF0 || (e.code >> 8) == 0xFF;
}

const char* emcy_class_text(std::uint16_t code) {
  if (code == 0x0000) return "error reset or no error";
  if (code == 0x8110) return "communication: CAN overrun";
  if (code == 0x8120) return "communication: CAN error passive";
  if (code == 0x8130) return "communication: life guard or heartbeat error";
  if (code == 0x8140) return "communication: recovered from bus-off";
  switch (code >> 12) {
    case 0x1: return "generic error";
    case 0x2: return "current";
    case 0x3: return "voltage";
    case 0x4: return "temperature";
    case 0x5: return "device hardware";
    case 0x6: return "device software";
    case 0x7: return "additional modules";
    case 0x8: return (code >> 8) == 0x81 ? "communication" : "monitoring";
    case 0x9: return "external error";
    case 0xF: return (code >> 8) == 0xFF ? "device specific" : "additional functions";
    default: return "unknown error class";
  }
}

const char* sdo_abort_text(std::uint32_t code) {
  switch (code) {
    case 0x05030000: return "toggle bit not alternated";
    case 0x05040000: return "SDO protocol timed out";
    case 0x05040001: return "client/server command specifier not valid or unknown";
    case 0x05040002: return "invalid block size (block mode only)";
    case 0x05040003: return "invalid sequence number (block mode only)";
    case 0x05040004: return "CRC error (block mode only)";
    case 0x05040005: return "out of memory";
    case 0x06010000: return "unsupported access to an object";
    case 0x06010001: return "attempt to read a write only object";
    case 0x06010002: return "attempt to write a read only object";
    case 0x06020000: return "object does not exist in the object dictionary";
    case 0x06040041: return "object cannot be mapped to the PDO";
    case 0x06040042: return "the number and length of the objects to be mapped would exceed PDO length";
    case 0x06040043: return "general parameter incompatibility reason";
    case 0x06040047: return "general internal incompatibility in the device";
    case 0x06060000: return "access failed due to a hardware error";
    case 0x06070010: return "data type does not match, length of service parameter does not match";
    case 0x06070012: return "data type does not match, length of service parameter too high";
    case 0x06070013: return "data type does not match, length of service parameter too low";
    case 0x06090011: return "sub-index does not exist";
    case 0x06090030: return "invalid value for parameter (download only)";
    case 0x06090031: return "value of parameter written too high (download only)";
    case 0x06090032: return "value of parameter written too low (download only)";
    case 0x06090036: return "maximum value is less than minimum value";
    case 0x060A0023: return "resource not available: SDO connection";
    case 0x08000000: return "general error";
    case 0x08000020: return "data cannot be transferred or stored to the application";
    case 0x08000021: return "data cannot be transferred or stored to the application because of local control";
    case 0x08000022:
      return "data cannot be transferred or stored to the application because of the present device state";
    case 0x08000023: return "object dictionary dynamic generation fails or no object dictionary is present";
    case 0x08000024: return "no data available";
    default: return "unknown abort code";
  }
}

can::Frame encode_sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                               std::uint8_t size) {
  // ccs = 1, expedited, size indicated: 0x2F / 0x2B / 0x27 / 0x23 for 1..4 bytes.
  const std::uint8_t n = static_cast<std::uint8_t>(4 - size);
  can::Frame f = sdo_frame(kSdoRxBase + node, static_cast<std::uint8_t>(0x23 | (n << 2)), index, sub);
  const std::uint32_t mask = size >= 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1u);
  put_u32(f, 4, value & mask);
  return f;
}

can::Frame encode_sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub) {
  return sdo_frame(kSdoRxBase + node, 0x40, index, sub);
}

can::Frame encode_sdo_upload_segment(NodeId node, bool toggle) {
  can::Frame f = frame(kSdoRxBase + node, 8);
  f.data[0] = static_cast<std::uint8_t>(0x60 | (toggle ? 0x10 : 0x00));
  return f;
}

can::Frame encode_sdo_abort(NodeId node, bool to_server, std::uint16_t index, std::uint8_t sub, std::uint32_t code) {
  can::Frame f = sdo_frame((to_server ? kSdoRxBase : kSdoTxBase) + node, 0x80, index, sub);
  put_u32(f, 4, code);
  return f;
}

can::Frame encode_sdo_download_response(NodeId node, std::uint16_t index, std::uint8_t sub) {
  return sdo_frame(kSdoTxBase + node, 0x60, index, sub);
}

can::Frame encode_sdo_upload_expedited(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                       std::uint8_t size) {
  const std::uint8_t n = static_cast<std::uint8_t>(4 - size);
  can::Frame f = sdo_frame(kSdoTxBase + node, static_cast<std::uint8_t>(0x43 | (n << 2)), index, sub);
  const std::uint32_t mask = size >= 4 ? 0xFFFFFFFFu : ((1u << (8 * size)) - 1u);
  put_u32(f, 4, value & mask);
  return f;
}

can::Frame encode_sdo_upload_segmented(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t total_size) {
  can::Frame f = sdo_frame(kSdoTxBase + node, 0x41, index, sub);
  put_u32(f, 4, total_size);
  return f;
}

can::Frame encode_sdo_upload_segment_response(NodeId node, bool toggle, const std::uint8_t* data, std::uint8_t size,
                                              bool last) {
  can::Frame f = frame(kSdoTxBase + node, 8);
  f.data[0] = static_cast<std::uint8_t>((toggle ? 0x10 : 0x00) | ((7 - size) << 1) | (last ? 0x01 : 0x00));
  for (std::uint8_t i = 0; i < size && i < 7; ++i) f.data[1 + i] = data[i];
  return f;
}

std::optional<SdoMessage> decode_sdo(const can::Frame& f, NodeId node, bool from_server) {
  const std::uint32_t id = (from_server ? kSdoTxBase : kSdoRxBase) + node;
  if (f.id != id || f.rtr || f.extended || f.len != 8) return std::nullopt;
  SdoMessage m;
  const std::uint8_t cmd = f.data[0];
  m.index = get_u16(f, 1);
  m.sub = f.data[3];
  if (cmd == 0x80) {
    m.command = SdoCommand::kAbort;
    m.value = get_u32(f, 4);
    return m;
  }
  const std::uint8_t cs = cmd >> 5;
  if (from_server) {
    if (cs == 3 && cmd == 0x60) {
      m.command = SdoCommand::kDownloadResponse;
      return m;
    }
    if (cs == 2) {
      const bool expedited = cmd & 0x02;
      m.size_indicated = cmd & 0x01;
      m.value = get_u32(f, 4);
      if (expedited) {
        m.command = SdoCommand::kUploadExpeditedResponse;
        m.size = m.size_indicated ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 0x03)) : 0;
      } else {
        m.command = SdoCommand::kUploadSegmentedResponse;
      }
      return m;
    }
    if (cs == 0) {
      m.command = SdoCommand::kUploadSegmentResponse;
      m.index = 0;
      m.sub = 0;
      m.toggle = cmd & 0x10;
      m.size = static_cast<std::uint8_t>(7 - ((cmd >> 1) & 0x07));
      m.last = cmd & 0x01;
      for (int i = 0; i < 7; ++i) m.segment[i] = f.data[1 + i];
      return m;
    }
    return std::nullopt;
  }
  if (cs == 1) {
    if (!(cmd & 0x02)) return std::nullopt;  // segmented download: not supported by this stack
    m.command = SdoCommand::kDownloadRequest;
    m.size_indicated = cmd & 0x01;
    m.size = m.size_indicated ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 0x03)) : 4;
    m.value = get_u32(f, 4);
    return m;
  }
  if (cmd == 0x40) {
    m.command = SdoCommand::kUploadRequest;
    return m;
  }
  if ((cmd & 0xEF) == 0x60) {
    m.command = SdoCommand::kUploadSegmentRequest;
    m.index = 0;
    m.sub = 0;
    m.toggle = cmd & 0x10;
    return m;
  }
  return std::nullopt;
}

}  // namespace afsd::canopen
