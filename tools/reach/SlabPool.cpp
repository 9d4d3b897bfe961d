#include "tools/reach/SlabPool.hpp"

namespace qrecover::reach {
namespace {

// A few microseconds of polling before a thread sleeps: longer than the gap between two
// stages of a small grid, short next to a time slice.
constexpr int kSpins = 2000;

void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

}  // namespace

SlabPool::SlabPool(std::size_t threads) {
  for (std::size_t w = 1; w < threads; ++w) {
    workers_.emplace_back([this, w] { workerLoop(w); });
  }
}

SlabPool::~SlabPool() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
    generation_.fetch_add(1);
  }
  wake_.notify_all();
  for (auto& worker : workers_) {
    worker.join();
  }
}

void SlabPool::drain(std::size_t worker) {
  while (true) {
    const std::size_t slab = next_.fetch_add(1, std::memory_order_relaxed);
    if (slab >= slabs_) {
      return;
    }
    try {
      (*job_)(slab, worker);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) {
        error_ = std::current_exception();
      }
      next_.store(slabs_, std::memory_order_relaxed);
    }
  }
}

void SlabPool::workerLoop(std::size_t worker) {
  std::size_t seen = 0;
  while (true) {
    for (int i = 0; i < kSpins && generation_.load(std::memory_order_acquire) == seen; ++i) {
      relax();
    }
    if (generation_.load(std::memory_order_acquire) == seen) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load()) {
      return;
    }
    drain(worker);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      // The last one out; the caller may be asleep.
      std::lock_guard lock(mutex_);
      done_.notify_one();
    }
  }
}

void SlabPool::run(std::size_t slabs, const std::function<void(std::size_t, std::size_t)>& job) {
  {
    std::lock_guard lock(mutex_);
    job_ = &job;
    slabs_ = slabs;
    error_ = nullptr;
    next_.store(0, std::memory_order_relaxed);
    pending_.store(workers_.size(), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
  }
  wake_.notify_all();
  drain(0);
  for (int i = 0; i < kSpins && pending_.load(std::memory_order_acquire) != 0; ++i) {
    relax();
  }
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return pending_.load(std::memory_order_acquire) == 0; });
  job_ = nullptr;
  if (error_) {
    std::rethrow_exception(error_);
  }
}

}  // namespace qrecover::reach
