// A DDS reader listener that takes every sample of one topic on Fast DDS's listener thread and hands
// each valid one to a callback: how afsd-monitor and afsd-web follow the daemon's topics.
#pragma once

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <utility>

namespace afsd::tools {

template <typename Msg>
class Listener : public eprosima::fastdds::dds::DataReaderListener {
 public:
  explicit Listener(std::function<void(const Msg&)> on_sample) : on_sample_(std::move(on_sample)) {}
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    Msg sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_sample_(sample);
    }
  }

 private:
  std::function<void(const Msg&)> on_sample_;
};

}  // namespace afsd::tools
