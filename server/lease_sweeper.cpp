#include "lease_sweeper.hpp"

#include <chrono>
#include <cstdio>
#include <exception>

#include "store.hpp"

namespace shearflow {

LeaseSweeper::LeaseSweeper(Store& store, double interval_seconds)
    : store_(store), interval_(interval_seconds), thread_([this] { run(); }) {}

LeaseSweeper::~LeaseSweeper() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void LeaseSweeper::run() {
  std::unique_lock lock(mutex_);
  while (!wake_.wait_for(lock, std::chrono::duration<double>(interval_),
                         [this] { return stopping_; })) {
    lock.unlock();
    try {
      store_.expire_leases();
    } catch (const std::exception& error) {
      std::fprintf(stderr, "shearflow-server: lease sweep failed: %s\n", error.what());
    }
    lock.lock();
  }
}

}  // namespace shearflow
