#pragma once
// The command line of qrecover-emu.
#include <optional>
#include <string>
#include <vector>

namespace qrecover::emu {

struct EmuOptions {
  std::string config_path;            ///< --config FILE: the daemon's qrecoverd.toml (required)
  std::string interface;              ///< --interface IF: overrides can.interface; empty keeps it
  double duration_s = 0.0;            ///< --duration S: stop after S seconds; 0 runs until a signal
  bool log_status = false;            ///< --log-status: print each ESC's state once a second
  std::string trace_path;             ///< --trace FILE: CSV of every output command change
  bool resume_after_timeout = false;  ///< --resume-after-timeout: AM32's lenient resume
  std::string scenario_path;          ///< --scenario FILE: the vehicle's run; empty = at rest
  std::string truth_path;             ///< --truth FILE: ground truth CSV at 1 kHz
  bool imu = true;                    ///< --no-imu: no CUSE spidev device (ESC-only tests)
  bool open_loop = false;             ///< --open-loop: motors hold the scenario's command
  double hold_s = 0.0;                ///< --hold S: a free scenario held still for S, then released
  bool help = false;                  ///< --help
};

struct ParsedOptions {
  std::optional<EmuOptions> options;  ///< set when the command line is valid
  std::string error;                  ///< otherwise why not
};

[[nodiscard]] ParsedOptions parseEmuOptions(const std::vector<std::string>& args);
[[nodiscard]] std::string emuUsage();

}  // namespace qrecover::emu
