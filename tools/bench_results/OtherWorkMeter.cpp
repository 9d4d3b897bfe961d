#include "tools/bench_results/OtherWorkMeter.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>

namespace qrecover::bench {
namespace {

// Non-idle time of all CPUs from the first line of /proc/stat [s]; -1 if unknown.
double machineBusySeconds() {
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0,
                     steal = 0;
  std::FILE* file = std::fopen("/proc/stat", "r");
  if (file == nullptr) {
    return -1.0;
  }
  const int fields = std::fscanf(file, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &user, &nice,
                                 &system, &idle, &iowait, &irq, &softirq, &steal);
  std::fclose(file);
  if (fields != 8) {
    return -1.0;
  }
  const auto ticks = static_cast<double>(user + nice + system + irq + softirq + steal);
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace

double processCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto toSeconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_usec) * 1e-6;
  };
  return toSeconds(usage.ru_utime) + toSeconds(usage.ru_stime);
}

OtherWorkMeter::OtherWorkMeter()
    : machine_start_(machineBusySeconds()), self_start_(processCpuSeconds()) {}

double OtherWorkMeter::others() const {
  if (machine_start_ < 0.0) {
    return -1.0;
  }
  return (machineBusySeconds() - machine_start_) - (processCpuSeconds() - self_start_);
}

void OtherWorkMeter::report(double wall_seconds) const {
  const double used = others();
  if (used > 0.05 * wall_seconds) {
    std::fprintf(stderr,
                 "warning: other processes used %.1f CPU-s during this %.1f s run; the figures "
                 "may be high and noisy\n",
                 used, wall_seconds);
  }
}

}  // namespace qrecover::bench
