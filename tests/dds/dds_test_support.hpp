// Test-side DDS helpers: a reader that collects every sample, and generous waits. Waits only bound
// how long a broken build hangs; tests assert on content, never on how fast it arrived.
#pragma once

#include <chrono>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "dds/topics.hpp"

namespace afsd::test {

namespace fdds = eprosima::fastdds::dds;

inline constexpr auto kDeliveryWait = std::chrono::seconds(15);

inline bool eventually(const std::function<bool()>& condition,
                       std::chrono::steady_clock::duration wait = kDeliveryWait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  while (!condition()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

template <typename Msg>
class Collector : public fdds::DataReaderListener {
 public:
  void on_data_available(fdds::DataReader* reader) override {
    Msg sample;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back(sample);
    }
  }
  std::vector<Msg> samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }
  std::size_t count() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Msg> samples_;
};

inline bool reader_matched(fdds::DataReader* reader) {
  return eventually([reader] {
    fdds::SubscriptionMatchedStatus status;
    reader->get_subscription_matched_status(status);
    return status.current_count > 0;
  });
}

inline bool writer_matched(fdds::DataWriter* writer) {
  return eventually([writer] {
    fdds::PublicationMatchedStatus status;
    writer->get_publication_matched_status(status);
    return status.current_count > 0;
  });
}

}  // namespace afsd::test
