// WorkerPool: persistent threads woken by a generation counter (policies/trainer_pool.h).
#include "policies/trainer_pool.h"

#include <stdexcept>
#include <string>
#include <system_error>

namespace gear::policies {

WorkerPool::WorkerPool(int threads) : size_(threads) {
  if (threads < 1) throw std::invalid_argument("WorkerPool: threads must be >= 1, got " + std::to_string(threads));
  try {
    for (int k = 1; k < threads; ++k) threads_.emplace_back([this, k] { loop(k); });
  } catch (const std::system_error& e) {
    // the destructor does not run for a half-built pool: stop and join what did start
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    start_cv_.notify_all();
    for (auto& t : threads_) t.join();
    throw std::runtime_error("cannot start " + std::to_string(threads) + " worker threads (" +
                             std::to_string(threads_.size() + 1) + " did): " + e.what());
  }
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::run(const std::function<void(int)>& fn) {
  if (size_ == 1) {
    fn(0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = &fn;
    pending_ = size_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  start_cv_.notify_all();
  std::exception_ptr mine;
  try {
    fn(0);
  } catch (...) {
    mine = std::current_exception();
  }
  std::unique_lock<std::mutex> lock(mu_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
  if (mine) std::rethrow_exception(mine);
  if (error_) std::rethrow_exception(error_);
}

void WorkerPool::loop(int k) {
  long long seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    std::exception_ptr err;
    try {
      (*job)(k);
    } catch (...) {
      err = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (err && !error_) error_ = err;
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

}  // namespace gear::policies
