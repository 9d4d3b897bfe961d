#pragma once
// Runs a job over a fixed set of slabs on a fixed set of threads. Slabs are handed out one at a
// time from a shared counter (dynamic assignment, so a slow core does not hold the others
// back), but what each slab computes never depends on which thread runs it or on how many
// threads there are: the partition is the caller's and is fixed by the grid alone.
//
// A solve runs thousands of short jobs (one per Runge-Kutta stage, a millisecond or less
// each), so a waiting thread spins briefly on the job counter before it sleeps on the
// condition variable: the wake-up latency of a sleeping thread would otherwise dominate small
// grids.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace qrecover::reach {

class SlabPool {
 public:
  /// threads >= 1: the calling thread plus threads - 1 workers.
  explicit SlabPool(std::size_t threads);
  ~SlabPool();
  SlabPool(const SlabPool&) = delete;
  SlabPool& operator=(const SlabPool&) = delete;

  [[nodiscard]] std::size_t threads() const noexcept { return workers_.size() + 1; }

  /// Calls job(slab, worker) for every slab in [0, slabs), worker in [0, threads()), and
  /// returns when all are done. An exception from a job is rethrown here (the first one).
  void run(std::size_t slabs, const std::function<void(std::size_t, std::size_t)>& job);

 private:
  void workerLoop(std::size_t worker);
  void drain(std::size_t worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(std::size_t, std::size_t)>* job_ = nullptr;
  std::size_t slabs_ = 0;
  std::atomic<std::size_t> next_{0};
  std::atomic<std::size_t> pending_{0};     // workers not finished with this generation
  std::atomic<std::size_t> generation_{0};  // bumped per job
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;  // guarded by mutex_
};

}  // namespace qrecover::reach
