#pragma once

// Single-producer single-consumer ring that carries fixed-size records out of
// the 1 kHz real-time loop to a normal-priority thread on another CPU.
//
// The producer side is the real-time loop, so tryPush() never blocks, never
// allocates and makes no system call: when the ring is full the new record is
// dropped and counted, because a late control cycle is worse than a lost log
// line. Exactly one thread may push and exactly one (other) thread may pop.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <type_traits>

namespace qrecover::rt {

// 64 rather than std::hardware_destructive_interference_size: GCC warns
// (-Winterference-size, an error here) when that constant is used in a header,
// since its value may change with -mtune and so silently change the layout.
// 64 bytes is the line size of the x86-64 and ARMv8 cores we fly and test on.
inline constexpr std::size_t kCacheLineSize = 64;

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>,
                "records are copied in and out by assignment and must not own resources");
  static_assert(std::is_default_constructible_v<T>,
                "the slots are value-initialised once, in the constructor");
  static_assert(std::atomic<std::size_t>::is_always_lock_free,
                "a lock inside the atomics could block the real-time producer");

 public:
  // capacity must be a non-zero power of two so that a slot is `index & mask`.
  // The storage is allocated and value-initialised here, once: touching every
  // page now (and mlockall() keeping it resident) means the real-time loop
  // never takes a first-touch page fault.
  explicit SpscRing(std::size_t capacity)
      : mask_(checkedCapacity(capacity) - 1), slots_(std::make_unique<T[]>(capacity)) {}

  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer only. Copies `record` into the ring, or drops it and counts the
  // drop when the ring is full. Wait-free: a bounded number of loads/stores.
  bool tryPush(const T& record) noexcept {
    // Only this thread writes head, so relaxed reads our own last value.
    const std::size_t head = producer_.head.load(std::memory_order_relaxed);
    if (head - producer_.cachedTail == capacity()) {
      // Looks full: refresh the cached tail (touching the consumer's line only
      // now, not on every push). Acquire pairs with the consumer's release of
      // tail so its reads of the slots we are about to overwrite are finished.
      producer_.cachedTail = consumer_.tail.load(std::memory_order_acquire);
      if (head - producer_.cachedTail == capacity()) {
        // Single writer: a plain load+store avoids a locked read-modify-write.
        // Relaxed because nothing else is published through the counter.
        producer_.overflow.store(producer_.overflow.load(std::memory_order_relaxed) + 1,
                                 std::memory_order_relaxed);
        return false;
      }
    }
    slots_[head & mask_] = record;
    // Release publishes the slot contents written above to the consumer.
    producer_.head.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. Moves the oldest record into `out`; false (and `out`
  // untouched) when the ring is empty.
  [[nodiscard]] bool tryPop(T& out) noexcept {
    const std::size_t tail = consumer_.tail.load(std::memory_order_relaxed);
    if (tail == consumer_.cachedHead) {
      // Acquire pairs with the producer's release of head: the slot contents
      // up to the new head are visible before we read them.
      consumer_.cachedHead = producer_.head.load(std::memory_order_acquire);
      if (tail == consumer_.cachedHead) {
        return false;
      }
    }
    out = slots_[tail & mask_];
    // Release hands the slot back: our read above happens before the
    // producer's next write to it.
    consumer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const noexcept { return mask_ + 1; }

  // Producer only. The records in the ring as the producer sees it: never fewer than there
  // are (the consumer may have taken some since), so that a producer can keep room for what
  // must get through. Touches the consumer's line, unlike tryPush() on most calls.
  std::size_t producerFill() const noexcept {
    return producer_.head.load(std::memory_order_relaxed) -
           consumer_.tail.load(std::memory_order_acquire);
  }

  // Records dropped by tryPush() because the ring was full. Any thread may
  // read it; the value is exact once the producer has stopped and that stop
  // has been synchronised with (join, or an acquire of a "done" flag).
  std::uint64_t overflowCount() const noexcept {
    return producer_.overflow.load(std::memory_order_relaxed);
  }

 private:
  static std::size_t checkedCapacity(std::size_t capacity) {
    if (capacity == 0 || (capacity & (capacity - 1)) != 0) {
      throw std::invalid_argument("SpscRing capacity must be a non-zero power of two");
    }
    return capacity;
  }

  // Indices count records since construction and are never wrapped by hand:
  // `head - tail` is the fill level in unsigned (mod 2^64) arithmetic, and
  // `index & mask` stays right across the 2^64 wrap because the capacity, a
  // power of two, divides 2^64. (At 10^9 records/s the wrap is 584 years off.)

  // Written by the producer, each on its own cache line so that the two
  // threads' writes never invalidate each other's line (false sharing).
  struct alignas(kCacheLineSize) ProducerSide {
    std::atomic<std::size_t> head{0};
    std::size_t cachedTail{0};  // producer's last view of consumer_.tail
    std::atomic<std::uint64_t> overflow{0};
  };
  struct alignas(kCacheLineSize) ConsumerSide {
    std::atomic<std::size_t> tail{0};
    std::size_t cachedHead{0};  // consumer's last view of producer_.head
  };

  // Read-only after construction, shared by both threads on a line of its own.
  alignas(kCacheLineSize) const std::size_t mask_;
  const std::unique_ptr<T[]> slots_;
  ProducerSide producer_;
  ConsumerSide consumer_;
};

}  // namespace qrecover::rt
