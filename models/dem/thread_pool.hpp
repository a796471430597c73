// A fixed team of worker threads for the engine's parallel phases. The caller is worker 0; every
// dispatch runs task(t) once for each t in [0, size()) and returns when all are done. Work is split
// by the caller in a fixed way, so which thread computes what never depends on timing.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <thread>
#include <vector>

namespace afsd::dem {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }
  void run(const std::function<void(int)>& task);

 private:
  void worker_loop(int index);

  std::vector<std::thread> workers_;
  const std::function<void(int)>* task_ = nullptr;
  std::atomic<std::uint64_t> epoch_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
};

// Default thread count: all cores the process may use.
int hardware_threads();

}  // namespace afsd::dem
