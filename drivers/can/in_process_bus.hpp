// A CAN bus inside one process: several endpoints, each a CanBus, exchanging frames with the
// semantics of SocketCAN on one interface: a frame sent by one endpoint reaches every other endpoint
// (not the sender), all receivers see all frames in one global order, filters apply per endpoint, a
// full receive queue drops the frame and counts an overflow. The bus also carries a controller
// state that tests and the simulation can set (error-passive, bus-off, down), which every endpoint
// reports and which blocks sending while bus-off or down, as a real controller would.
//
// Lock-free: each (receiver, sender) pair has its own single-producer/single-consumer ring, and a
// global sequence number taken at send time merges the rings in order. So each endpoint may be used
// by its own thread (one thread per endpoint), with no locks on send or receive.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "drivers/can/can_bus.hpp"

namespace afsd::can {

class InProcessBus {
 public:
  struct Options {
    std::size_t max_endpoints = 8;
    std::size_t queue_capacity_frames = 256;  // per sender, per receiver; rounded up to a power of two
  };
  InProcessBus();
  explicit InProcessBus(const Options& options);
  ~InProcessBus();
  InProcessBus(const InProcessBus&) = delete;
  InProcessBus& operator=(const InProcessBus&) = delete;

  // A new endpoint. Setup time; throws CanError when max_endpoints are taken. The endpoint must not
  // outlive the bus.
  std::unique_ptr<CanBus> open();

  // The controller state all endpoints report. Leaving bus-off or down counts as a recovery.
  void set_state(BusState state) { state_.store(state, std::memory_order_release); }
  BusState state() const { return state_.load(std::memory_order_acquire); }

 private:
  class Endpoint;
  struct Slot {
    std::uint64_t sequence;
    Frame frame;
  };
  struct Ring {
    std::vector<Slot> slots;
    alignas(64) std::atomic<std::size_t> head{0};  // written by the receiver
    alignas(64) std::atomic<std::size_t> tail{0};  // written by the sender
    std::atomic<std::uint64_t> dropped{0};         // written by the sender when the ring is full
  };
  Ring& ring(std::size_t receiver, std::size_t sender) { return rings_[receiver * options_.max_endpoints + sender]; }

  Options options_;
  std::size_t mask_;
  std::unique_ptr<Ring[]> rings_;
  std::atomic<std::size_t> opened_{0};
  std::atomic<std::uint64_t> sequence_{0};
  std::atomic<BusState> state_{BusState::kErrorActive};
};

}  // namespace afsd::can
