#pragma once
// Other work on the machine steals the CPUs a benchmark runs on, which shows in its figures. The
// CPU time the whole machine used during a measurement minus what this process used is what
// others took; a benchmark says so when it is noticeable rather than let the figures pass as
// representative.
namespace qrecover::bench {

/// This process's user + system CPU time [s].
double processCpuSeconds();

class OtherWorkMeter {
 public:
  OtherWorkMeter();
  /// CPU-seconds others used since construction; negative if /proc/stat cannot be read.
  [[nodiscard]] double others() const;
  /// Warns on stderr when others used more than 5 % of one CPU over `wall_seconds`.
  void report(double wall_seconds) const;

 private:
  double machine_start_;
  double self_start_;
};

}  // namespace qrecover::bench
