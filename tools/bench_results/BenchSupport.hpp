#pragma once
// What every in-process benchmark needs: a value the optimiser may not discard, the median of
// several timed runs after a warm-up, and whether this build's figures may be recorded at all.
#include <algorithm>
#include <chrono>
#include <vector>

namespace qrecover::bench {

using BenchClock = std::chrono::steady_clock;

/// Keeps the compiler from discarding a value it could prove unused.
template <class T>
void keep(const T& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

inline double medianOf(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

inline double secondsOf(BenchClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

/// run() returns one figure; the first call warms caches, page tables and the CPU's clock.
template <class F>
double medianOfRuns(int runs, F&& run) {
  run();
  std::vector<double> values;
  for (int i = 0; i < runs; ++i) {
    values.push_back(run());
  }
  return medianOf(values);
}

/// Figures from a debug or sanitizer build would mislead whoever reads the results file: such a
/// build prints them but does not record them. Why not, or nullptr.
inline const char* unrepresentativeBuild() {
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
  return "a sanitizer build";
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer) || __has_feature(address_sanitizer)
  return "a sanitizer build";
#endif
#endif
#ifndef __OPTIMIZE__
  return "an unoptimised build (configure with -DCMAKE_BUILD_TYPE=Release)";
#else
  return nullptr;
#endif
}

}  // namespace qrecover::bench
