#pragma once
// Records where a thread takes its minor page faults: a software perf event
// (PERF_COUNT_SW_PAGE_FAULTS_MIN, one sample per fault) with the faulting
// instruction and data address, read from its ring after the fact. A test
// that asserts "no page fault" uses it to say which page, in which mapping,
// and from which code, when the assertion fails.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

namespace qrecover::testing {

class PageFaultSampler {
 public:
  struct Fault {
    std::uint64_t ip = 0;       ///< the faulting instruction (may be in the kernel)
    std::uint64_t address = 0;  ///< the faulting data address
  };

  /// Starts sampling the thread `tid` of this process; ok() tells whether it could.
  explicit PageFaultSampler(pid_t tid);
  ~PageFaultSampler();
  PageFaultSampler(const PageFaultSampler&) = delete;
  PageFaultSampler& operator=(const PageFaultSampler&) = delete;

  [[nodiscard]] bool ok() const { return ring_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }

  /// The faults sampled so far (up to the ring's capacity).
  [[nodiscard]] std::vector<Fault> faults() const;

  /// One line per fault: its addresses and the /proc/self/maps lines that hold them.
  [[nodiscard]] static std::string describe(const std::vector<Fault>& faults);

 private:
  int fd_ = -1;
  void* ring_ = nullptr;
  std::size_t ring_bytes_ = 0;
  std::string error_;
};

}  // namespace qrecover::testing
