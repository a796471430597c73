// CiA 301 frame codecs: NMT, SYNC, heartbeat, EMCY and SDO, byte-exact, shared by the master and
// the simulated drives. Pure functions on can::Frame: no allocation, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "drivers/can/can_bus.hpp"

namespace afsd::canopen {

using NodeId = std::uint8_t;  // 1..127; 0 addresses all nodes in NMT
inline constexpr NodeId kMaxNodeId = 127;

// Function codes (COB-ID bases) of the predefined connection set.
inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kSyncCobId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdoBase[4] = {0x180, 0x280, 0x380, 0x480};
inline constexpr std::uint32_t kRpdoBase[4] = {0x200, 0x300, 0x400, 0x500};
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

// ---- NMT -------------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};
const char* to_string(NmtCommand command);

can::Frame encode_nmt(NmtCommand command, NodeId node);  // node 0 = all nodes
struct NmtRequest {
  NmtCommand command;
  NodeId node;
};
std::optional<NmtRequest> decode_nmt(const can::Frame& frame);

// ---- SYNC ------------------------------------------------------------------------------------
can::Frame encode_sync();
inline bool is_sync(const can::Frame& f) { return f.id == kSyncCobId && !f.rtr && f.len == 0; }

// ---- heartbeat (NMT error control) -------------------------------------------------------------
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};
const char* to_string(NmtState state);

can::Frame encode_heartbeat(NodeId node, NmtState state);
struct Heartbeat {
  NodeId node;
  NmtState state;
};
// Also rejects state bytes CiA 301 does not define (the toggle bit is masked off).
std::optional<Heartbeat> decode_heartbeat(const can::Frame& frame);

// ---- EMCY ------------------------------------------------------------------------------------
struct Emcy {
  std::uint16_t code = 0;           // 0x0000 = error reset / no error
  std::uint8_t error_register = 0;  // object 0x1001
  std::array<std::uint8_t, 5> manufacturer{};
};
can::Frame encode_emcy(NodeId node, const Emcy& emcy);
struct EmcyMessage {
  NodeId node;
  Emcy emcy;
};
std::optional<EmcyMessage> decode_emcy(const can::Frame& frame);
// What CiA 301 says an EMCY must look like (object 0x1001, the error register, and the error code
// classes): a non-zero code with the generic error bit (bit 0) set, the reserved bit 6 clear, and
// a code of a class CiA 301 defines (not 0x0001..0x0FFF, 0xA000..0xEFFF or 0xF100..0xFEFF).
// An EMCY that fails it is junk, not an error of the node.
bool emcy_well_formed(const Emcy& emcy);
// The CiA 301 error class of a code ("current", "voltage", "communication: heartbeat/life guard"...).
const char* emcy_class_text(std::uint16_t code);

// ---- SDO -------------------------------------------------------------------------------------
// Abort codes of CiA 301 (section 7.2.4.3.17) and those this master raises itself.
namespace sdo_abort {
inline constexpr std::uint32_t kToggleBit = 0x05030000;
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kUnknownCommand = 0x05040001;
inline constexpr std::uint32_t kOutOfMemory = 0x05040005;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kParameterIncompatible = 0x06040043;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;
inline constexpr std::uint32_t kInvalidValue = 0x06090030;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
}  // namespace sdo_abort
// Text for every abort code CiA 301 defines; unknown codes get "unknown abort code".
const char* sdo_abort_text(std::uint32_t code);

enum class SdoCommand : std::uint8_t {
  kDownloadRequest,          // client: expedited download, 1..4 bytes
  kDownloadResponse,         // server: 0x60
  kUploadRequest,            // client: 0x40
  kUploadExpeditedResponse,  // server: 0x4F/0x4B/0x47/0x43 (0x42: size not indicated)
  kUploadSegmentedResponse,  // server: 0x41 (size in data) / 0x40 (no size)
  kUploadSegmentRequest,     // client: 0x60 | toggle << 4
  kUploadSegmentResponse,    // server: toggle << 4 | (7 - n) << 1 | last
  kAbort,                    // either: 0x80 + u32 code
};

// One decoded SDO frame. Which fields mean something depends on `command`.
struct SdoMessage {
  SdoCommand command = SdoCommand::kAbort;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  // expedited data (LE), segmented size, or abort code
  std::uint8_t size = 0;    // expedited: 1..4 bytes (0: size not indicated); segment: 0..7 bytes
  bool size_indicated = false;
  bool toggle = false;  // segment request/response
  bool last = false;    // segment response: no more segments
  std::array<std::uint8_t, 7> segment{};
};

// Client side (to 0x600 + node).
can::Frame encode_sdo_download(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                               std::uint8_t size);
can::Frame encode_sdo_upload(NodeId node, std::uint16_t index, std::uint8_t sub);
can::Frame encode_sdo_upload_segment(NodeId node, bool toggle);
// Either side: `to_server` picks 0x600 + node (client aborting) or 0x580 + node (server aborting).
can::Frame encode_sdo_abort(NodeId node, bool to_server, std::uint16_t index, std::uint8_t sub, std::uint32_t code);
// Server side (to 0x580 + node).
can::Frame encode_sdo_download_response(NodeId node, std::uint16_t index, std::uint8_t sub);
can::Frame encode_sdo_upload_expedited(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                                       std::uint8_t size);
can::Frame encode_sdo_upload_segmented(NodeId node, std::uint16_t index, std::uint8_t sub, std::uint32_t total_size);
can::Frame encode_sdo_upload_segment_response(NodeId node, bool toggle, const std::uint8_t* data, std::uint8_t size,
                                              bool last);

// Decodes an SDO frame from a client (`from_server` false: COB-ID 0x600 + node) or from a server
// (true: 0x580 + node). Nothing when the frame is not such an SDO frame or its command is malformed.
std::optional<SdoMessage> decode_sdo(const can::Frame& frame, NodeId node, bool from_server);

}  // namespace afsd::canopen
