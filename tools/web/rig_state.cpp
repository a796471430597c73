#include "tools/web/rig_state.hpp"

namespace afsd::web {

void RigState::add(const std::string& topic, nlohmann::json sample) {
  sample["topic"] = topic;
  std::string event = "data: " + sample.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n\n";
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++samples_;
    if (topic == "drive_state") {
      const auto node = sample.value("node_id", 0ULL);
      drives_[node] = std::move(sample);
    } else if (topic == "alarm") {
      const auto key = std::make_pair(sample.value("code", 0U), sample.value("source", std::string()));
      // An info alarm is never active (daemon/alarm_book.hpp); a cleared one ends its pair.
      if (sample.value("active", false)) {
        ++raised_[{key.first, sample.value("severity", std::string())}];
        if (sample.value("severity", std::string()) != "info") active_[key] = sample;
      } else {
        active_.erase(key);
      }
      recent_alarms_.push_back(std::move(sample));
      if (recent_alarms_.size() > kRecentAlarmsKept) recent_alarms_.pop_front();
    } else if (topic == "dem_result") {
      ++dem_points_;
      if (sample.value("jammed", false)) ++dem_points_jammed_;
      latest_[topic] = sample;
      dem_results_.push_back(std::move(sample));
      if (dem_results_.size() > kDemResultsKept) dem_results_.pop_front();
    } else {
      if (topic == "setpoint") {
        last_setpoint_ = std::chrono::steady_clock::now();
        keep_history(sample);
      }
      latest_[topic] = std::move(sample);
    }
    events_.push_back(std::move(event));
    if (events_.size() > kEventsKept) {
      events_.pop_front();
      ++first_event_;
    }
  }
  event_added_.notify_all();
}

void RigState::keep_history(const nlohmann::json& setpoint) {
  const std::uint64_t t_ns = setpoint.value("time_unix_ns", 0ULL);
  if (!history_.empty() && t_ns < history_.back()["time_unix_ns"].get<std::uint64_t>() + kHistoryStepNs) return;
  nlohmann::json point{{"time_unix_ns", t_ns}};
  for (const char* key :
       {"omega_asked_rpm", "omega_cmd_rpm", "omega_measured_rpm", "u_asked_mm_s", "u_cmd_mm_s", "u_measured_mm_s"}) {
    point[key] = setpoint.value(key, nlohmann::json(nullptr));
  }
  const auto prediction = latest_.find("prediction");
  const bool predicted = prediction != latest_.end();
  point["rf"] = predicted ? prediction->second.value("rf", nlohmann::json(nullptr)) : nlohmann::json(nullptr);
  point["rf_crit"] = predicted ? prediction->second.value("rf_crit", nlohmann::json(nullptr)) : nlohmann::json(nullptr);
  history_.push_back(std::move(point));
  if (history_.size() > kHistoryPointsKept) history_.pop_front();
}

RigSnapshot RigState::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  RigSnapshot s;
  for (const char* topic : {"setpoint", "prediction", "loop_health", "configuration", "dem_result", "command_reply"}) {
    const auto at = latest_.find(topic);
    s.state[topic] = at == latest_.end() ? nlohmann::json(nullptr) : at->second;
  }
  s.state["drives"] = nlohmann::json::array();
  for (const auto& [node, d] : drives_) s.state["drives"].push_back(d);
  s.state["samples"] = samples_;
  // How long ago the daemon's last setpoint came: telemetry that has stopped shows as stale.
  s.state["setpoint_age_s"] =
      last_setpoint_
          ? nlohmann::json(std::chrono::duration<double>(std::chrono::steady_clock::now() - *last_setpoint_).count())
          : nlohmann::json(nullptr);
  s.alarms["active"] = nlohmann::json::array();
  for (const auto& [key, a] : active_) {
    s.alarms["active"].push_back(a);
    ++s.active_by_code[key.first];
  }
  s.alarms["recent"] = nlohmann::json(recent_alarms_);
  s.dem = nlohmann::json(dem_results_);
  s.raised_by_code = raised_;
  s.dem_points = dem_points_;
  s.dem_points_jammed = dem_points_jammed_;
  s.samples = samples_;
  return s;
}

nlohmann::json RigState::history() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return nlohmann::json(history_);
}

std::uint64_t RigState::next_event() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return first_event_ + events_.size();
}

std::string RigState::events_from(std::uint64_t& cursor, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  event_added_.wait_for(lock, timeout, [&] { return stopped_ || first_event_ + events_.size() > cursor; });
  if (stopped_) return {};
  cursor = std::max(cursor, first_event_);
  std::string text;
  for (; cursor < first_event_ + events_.size(); ++cursor) text += events_[cursor - first_event_];
  return text;
}

void RigState::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopped_ = true;
  }
  event_added_.notify_all();
}

bool RigState::stopped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stopped_;
}

}  // namespace afsd::web
