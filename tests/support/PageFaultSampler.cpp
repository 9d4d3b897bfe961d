#include "tests/support/PageFaultSampler.hpp"

#include <linux/perf_event.h>
#include <sys/mman.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace qrecover::testing {
namespace {

constexpr std::size_t kDataPages = 16;  // a power of two, as perf requires

std::size_t pageBytes() {
  return static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

// The /proc/self/maps line whose range holds `address`, or "(unmapped)".
std::string mappingOf(std::uint64_t address) {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    std::uint64_t begin = 0;
    std::uint64_t end = 0;
    if (std::sscanf(line.c_str(), "%" SCNx64 "-%" SCNx64, &begin, &end) == 2 && address >= begin &&
        address < end) {
      return line;
    }
  }
  return "(unmapped)";
}

}  // namespace

PageFaultSampler::PageFaultSampler(pid_t tid) {
  perf_event_attr attr{};
  attr.size = sizeof attr;
  attr.type = PERF_TYPE_SOFTWARE;
  attr.config = PERF_COUNT_SW_PAGE_FAULTS_MIN;
  attr.sample_period = 1;
  attr.sample_type = PERF_SAMPLE_IP | PERF_SAMPLE_ADDR;
  fd_ = static_cast<int>(syscall(SYS_perf_event_open, &attr, tid, -1, -1, PERF_FLAG_FD_CLOEXEC));
  if (fd_ < 0) {
    error_ = std::string("perf_event_open: ") + std::strerror(errno);
    return;
  }
  ring_bytes_ = (1 + kDataPages) * pageBytes();
  void* ring = mmap(nullptr, ring_bytes_, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (ring == MAP_FAILED) {
    error_ = std::string("mmap of the perf ring: ") + std::strerror(errno);
    return;
  }
  ring_ = ring;
}

PageFaultSampler::~PageFaultSampler() {
  if (ring_ != nullptr) {
    munmap(ring_, ring_bytes_);
  }
  if (fd_ >= 0) {
    close(fd_);
  }
}

std::vector<PageFaultSampler::Fault> PageFaultSampler::faults() const {
  std::vector<Fault> out;
  if (ring_ == nullptr) {
    return out;
  }
  const auto* meta = static_cast<const perf_event_mmap_page*>(ring_);
  const auto* data = static_cast<const unsigned char*>(ring_) + meta->data_offset;
  const std::uint64_t size = meta->data_size;
  const std::uint64_t head = __atomic_load_n(&meta->data_head, __ATOMIC_ACQUIRE);
  const std::uint64_t start = head > size ? head - size : 0;
  for (std::uint64_t at = start; at + sizeof(perf_event_header) <= head;) {
    perf_event_header header{};
    for (std::size_t i = 0; i < sizeof header; ++i) {
      reinterpret_cast<unsigned char*>(&header)[i] = data[(at + i) % size];
    }
    if (header.size == 0) {
      break;
    }
    if (header.type == PERF_RECORD_SAMPLE) {
      std::uint64_t fields[2] = {0, 0};  // PERF_SAMPLE_IP, then PERF_SAMPLE_ADDR
      for (std::size_t i = 0; i < sizeof fields; ++i) {
        reinterpret_cast<unsigned char*>(fields)[i] = data[(at + sizeof header + i) % size];
      }
      out.push_back({fields[0], fields[1]});
    }
    at += header.size;
  }
  return out;
}

std::string PageFaultSampler::describe(const std::vector<Fault>& faults) {
  std::ostringstream text;
  for (const Fault& f : faults) {
    char line[96];
    std::snprintf(line, sizeof line, "\n  ip 0x%" PRIx64 " address 0x%" PRIx64, f.ip, f.address);
    text << line << "\n    code in: " << mappingOf(f.ip)
         << "\n    data in: " << mappingOf(f.address);
  }
  return text.str();
}

}  // namespace qrecover::testing
