// Shared by the libFuzzer targets of tests/fuzz (docs/fuzzing.md): a private scratch directory for
// the readers that take a path, CAN frames cut from the fuzzer's bytes, and the seed writer of the
// targets whose seeds are binary (AFSD_FUZZ_WRITE_SEEDS=DIR ./fuzz_x writes them and exits).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "drivers/can/can_bus.hpp"

namespace afsd::fuzz {

// One directory per fuzzing process (libFuzzer's -fork and -jobs run several), removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::string pattern = (std::filesystem::temp_directory_path() / "afsd-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      std::perror("afsd-fuzz: mkdtemp");
      std::abort();
    }
    std::atexit([] { std::filesystem::remove_all(scratch_dir()); });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

// Writes the fuzzer's bytes to scratch_dir()/name (replacing the last input's) and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

// The input as a sequence of records of kFrameRecordBytes: an operation byte (what a stateful target
// does with the record), the identifier (2 bytes, little-endian; 11 bits unless extended), a flags
// byte (bits 0-3 length, clamped to 8; bit 4 RTR; bit 5 extended, then byte 0 of the data adds
// identifier bits 11-18) and 8 data bytes. A shorter tail is ignored.
inline constexpr std::size_t kFrameRecordBytes = 12;

struct FrameRecord {
  std::uint8_t op = 0;
  can::Frame frame;
};

class FrameRecords {
 public:
  FrameRecords(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  bool next(FrameRecord& r) {
    if (at_ + kFrameRecordBytes > size_) return false;
    const std::uint8_t* p = data_ + at_;
    at_ += kFrameRecordBytes;
    r.op = p[0];
    const std::uint8_t flags = p[3];
    r.frame = can::Frame{};
    r.frame.extended = (flags & 0x20) != 0;
    r.frame.rtr = (flags & 0x10) != 0;
    r.frame.len = static_cast<std::uint8_t>((flags & 0x0F) > 8 ? 8 : (flags & 0x0F));
    const std::uint32_t id = static_cast<std::uint32_t>(p[1] | (p[2] << 8));
    r.frame.id = r.frame.extended ? (id | static_cast<std::uint32_t>(p[4]) << 16) & 0x1FFFFFFF : id & 0x7FF;
    for (std::size_t i = 0; i < 8; ++i) r.frame.data[i] = p[4 + i];
    return true;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

// The record that next() turns back into `frame` with operation `op` (for seeds).
inline void append_record(std::vector<std::uint8_t>& out, std::uint8_t op, const can::Frame& frame) {
  out.push_back(op);
  out.push_back(static_cast<std::uint8_t>(frame.id));
  out.push_back(static_cast<std::uint8_t>(frame.id >> 8));
  out.push_back(static_cast<std::uint8_t>(frame.len | (frame.rtr ? 0x10 : 0) | (frame.extended ? 0x20 : 0)));
  for (std::uint8_t b : frame.data) out.push_back(b);
}

using Seed = std::pair<std::string, std::vector<std::uint8_t>>;

// With AFSD_FUZZ_WRITE_SEEDS=DIR in the environment: writes each seed to DIR/name and exits, so
// the committed binary seeds under tests/fuzz/corpus/ can be made again from the encoders.
template <class MakeSeeds>
void write_seeds_if_asked(MakeSeeds make_seeds) {
  const char* dir = std::getenv("AFSD_FUZZ_WRITE_SEEDS");
  if (dir == nullptr) return;
  std::filesystem::create_directories(dir);
  for (const Seed& seed : make_seeds()) {
    std::ofstream out(std::filesystem::path(dir) / seed.first, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(seed.second.data()), static_cast<std::streamsize>(seed.second.size()));
  }
  std::exit(0);
}

}  // namespace afsd::fuzz
