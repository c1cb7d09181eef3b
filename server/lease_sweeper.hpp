#pragma once

#include <condition_variable>
#include <mutex>
#include <thread>

namespace shearflow {

class Store;

// A background thread that puts jobs with expired leases back in the queue every
// `interval_seconds`; stops and joins on destruction.
class LeaseSweeper {
 public:
  LeaseSweeper(Store& store, double interval_seconds);
  ~LeaseSweeper();
  LeaseSweeper(const LeaseSweeper&) = delete;
  LeaseSweeper& operator=(const LeaseSweeper&) = delete;

 private:
  void run();
  Store& store_;
  double interval_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace shearflow
