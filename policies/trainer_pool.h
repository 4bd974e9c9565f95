// A fixed pool of worker threads for the trainer's parallel sections: run(fn) calls
// fn(k) for k = 0..size-1, k = 0 on the calling thread, and returns when all are done.
// Work is split by k, never by who comes first, so results depend on the thread count
// only. The first exception thrown by a worker is rethrown by run().
#pragma once
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace gear::policies {

class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return size_; }
  void run(const std::function<void(int)>& fn);

 private:
  void loop(int k);

  int size_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int)>* job_ = nullptr;
  long long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

// [begin, end) of part k when n items are split into parts as equal as possible
inline std::pair<int, int> split_range(int n, int parts, int k) {
  const long long b = static_cast<long long>(n) * k / parts;
  const long long e = static_cast<long long>(n) * (k + 1) / parts;
  return {static_cast<int>(b), static_cast<int>(e)};
}

}  // namespace gear::policies
