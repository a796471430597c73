#include "drivers/can/in_process_bus.hpp"

#include <array>
#include <bit>
#include <chrono>

namespace afsd::can {

class InProcessBus::Endpoint final : public CanBus {
 public:
  Endpoint(InProcessBus& bus, std::size_t index) : bus_(bus), index_(index), seen_state_(bus.state()) {}

  SendStatus send(const Frame& frame) override {
    const BusState s = observe_state();
    if (s == BusState::kBusOff || s == BusState::kDown) {
      ++stats_.send_failures;
      return s == BusState::kBusOff ? SendStatus::kBusOff : SendStatus::kDown;
    }
    const std::uint64_t sequence = bus_.sequence_.fetch_add(1, std::memory_order_relaxed);
    const std::size_t opened = bus_.opened_.load(std::memory_order_acquire);
    for (std::size_t r = 0; r < opened; ++r) {
      if (r == index_) continue;
      Ring& ring = bus_.ring(r, index_);
      const std::size_t tail = ring.tail.load(std::memory_order_relaxed);
      if (tail - ring.head.load(std::memory_order_acquire) > bus_.mask_) {
        ring.dropped.fetch_add(1, std::memory_order_relaxed);  // the receiver reports it as an overflow
        continue;
      }
      Slot& slot = ring.slots[tail & bus_.mask_];
      slot.sequence = sequence;
      slot.frame = frame;
      ring.tail.store(tail + 1, std::memory_order_release);
    }
    ++stats_.frames_sent;
    return SendStatus::kOk;
  }

  bool receive(Frame& out) override {
    observe_state();
    const std::size_t opened = bus_.opened_.load(std::memory_order_acquire);
    for (;;) {
      // Merge the per-sender rings by global sequence: the oldest waiting frame goes first.
      Ring* oldest = nullptr;
      std::uint64_t oldest_sequence = 0;
      for (std::size_t s = 0; s < opened; ++s) {
        if (s == index_) continue;
        Ring& ring = bus_.ring(index_, s);
        const std::size_t head = ring.head.load(std::memory_order_relaxed);
        if (head == ring.tail.load(std::memory_order_acquire)) continue;
        const std::uint64_t sequence = ring.slots[head & bus_.mask_].sequence;
        if (oldest == nullptr || sequence < oldest_sequence) {
          oldest = &ring;
          oldest_sequence = sequence;
        }
      }
      if (oldest == nullptr) return false;
      const std::size_t head = oldest->head.load(std::memory_order_relaxed);
      const Frame& frame = oldest->slots[head & bus_.mask_].frame;
      const bool pass = passes(frame.id);
      if (pass) out = frame;
      oldest->head.store(head + 1, std::memory_order_release);
      if (!pass) continue;
      out.timestamp = std::chrono::system_clock::now().time_since_epoch();
      ++stats_.frames_received;
      return true;
    }
  }

  BusState state() const override { return bus_.state(); }
  const BusStatistics& statistics() const override {
    count_overflows();
    return stats_;
  }

  void set_filters(std::span<const Filter> filters) override {
    if (filters.size() > filters_.size()) {
      throw CanError("the in-process bus takes at most " + std::to_string(filters_.size()) + " filters per endpoint");
    }
    filter_count_ = filters.size();
    for (std::size_t i = 0; i < filters.size(); ++i) filters_[i] = filters[i];
  }

 private:
  bool passes(std::uint32_t id) const {
    if (filter_count_ == 0) return true;
    for (std::size_t i = 0; i < filter_count_; ++i) {
      if (filters_[i].matches(id)) return true;
    }
    return false;
  }

  BusState observe_state() {
    const BusState now = bus_.state();
    if (now != seen_state_) {
      if (now == BusState::kBusOff) ++stats_.bus_off_events;
      if (now == BusState::kErrorActive && (seen_state_ == BusState::kBusOff || seen_state_ == BusState::kDown)) {
        ++stats_.recoveries;
      }
      seen_state_ = now;
    }
    return now;
  }

  void count_overflows() const {
    std::uint64_t dropped = 0;
    const std::size_t opened = bus_.opened_.load(std::memory_order_acquire);
    for (std::size_t s = 0; s < opened; ++s) dropped += bus_.ring(index_, s).dropped.load(std::memory_order_relaxed);
    stats_.receive_overflows = dropped;
  }

  InProcessBus& bus_;
  std::size_t index_;
  BusState seen_state_;
  mutable BusStatistics stats_;
  std::array<Filter, 16> filters_{};
  std::size_t filter_count_ = 0;
};

InProcessBus::InProcessBus() : InProcessBus(Options{}) {}

InProcessBus::InProcessBus(const Options& options)
    : options_(options),
      mask_(std::bit_ceil(options.queue_capacity_frames < 2 ? std::size_t{2} : options.queue_capacity_frames) - 1),
      rings_(new Ring[options.max_endpoints * options.max_endpoints]) {
  for (std::size_t i = 0; i < options_.max_endpoints * options_.max_endpoints; ++i) {
    rings_[i].slots.resize(mask_ + 1);
  }
}

InProcessBus::~InProcessBus() = default;

std::unique_ptr<CanBus> InProcessBus::open() {
  const std::size_t index = opened_.load(std::memory_order_acquire);
  if (index >= options_.max_endpoints) {
    throw CanError("the in-process bus is full (" + std::to_string(options_.max_endpoints) + " endpoints)");
  }
  auto endpoint = std::make_unique<Endpoint>(*this, index);
  opened_.store(index + 1, std::memory_order_release);
  return endpoint;
}

}  // namespace afsd::can
