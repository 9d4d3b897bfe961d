#include "tools/emulator/EmuOptions.hpp"

#include <cmath>
#include <cstdlib>

namespace qrecover::emu {

std::string emuUsage() {
  return "usage: qrecover-emu --config FILE [--scenario FILE] [--interface IF] [--duration S]\n"
         "                    [--truth FILE] [--no-imu] [--open-loop] [--log-status]\n"
         "                    [--hold S] [--trace FILE]\n"
         "                    [--resume-after-timeout]\n"
         "\n"
         "Emulates the vehicle for hardware-in-the-loop tests of qrecoverd: its four DroneCAN\n"
         "ESCs (AM32 behaviour) on a SocketCAN interface, and its ICM-42688-P as a spidev\n"
         "device (CUSE) at imu.spi_device, both driven by 6-DoF physics with bumper contact.\n"
         "\n"
         "  --config FILE     the daemon's qrecoverd.toml: can.interface, esc.node_ids,\n"
         "                    esc.esc_index, imu.spi_device, imu.rotation_deg, imu.lever_arm_m\n"
         "  --scenario FILE   the run: scene, initial state, motion mode, physics, IMU errors\n"
         "                    (tools/emulator/scenarios/; default: level at rest on the ground)\n"
         "  --truth FILE      write the ground truth (state, contact, motors, battery) as CSV\n"
         "                    at 1 kHz, time_ns on CLOCK_MONOTONIC\n"
         "  --no-imu          no spidev device (tests of the ESCs alone; needs no CUSE)\n"
         "  --open-loop       the motors hold the scenario's [run] command whatever the ESCs\n"
         "                    are told (a scripted hit without a controller)\n"
         "  --hold S          a free scenario's vehicle is held still where it starts for S\n"
         "                    seconds from when it is ready (the daemon calibrates, arms,\n"
         "                    streams its setpoint), then released with the scenario's\n"
         "                    velocity; the run time and the fault script count from the release\n"
         "  --interface IF    use IF instead of can.interface\n"
         "  --duration S      stop after S seconds (default: run until SIGINT/SIGTERM)\n"
         "  --log-status      print every ESC's state once a second\n"
         "  --trace FILE      write a CSV line whenever an ESC's output command changes:\n"
         "                    time_ns (CLOCK_MONOTONIC),node_id,esc_index,output,reason\n"
         "  --resume-after-timeout\n"
         "                    after the 250 ms command timeout, spin again on the next\n"
         "                    command as AM32 does (default: a zero command is needed first)\n"
         "\n"
         "Prints 'qrecover-emu: ready on IF' once listening (and the spidev device is up),\n"
         "and a summary on exit; with --duration or a scenario's run time it stops by itself.\n"
         "Exit status: 0 after the duration or a signal, 1 on a bad config or interface,\n"
         "2 on a bad command line.\n";
}

ParsedOptions parseEmuOptions(const std::vector<std::string>& args) {
  EmuOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    const bool has_value = i + 1 < args.size();
    if (arg == "--help" || arg == "-h") {
      options.help = true;
    } else if (arg == "--log-status") {
      options.log_status = true;
    } else if (arg == "--resume-after-timeout") {
      options.resume_after_timeout = true;
    } else if (arg == "--no-imu") {
      options.imu = false;
    } else if (arg == "--open-loop") {
      options.open_loop = true;
    } else if (arg == "--config" || arg == "--interface" || arg == "--duration" ||
               arg == "--trace" || arg == "--scenario" || arg == "--truth" || arg == "--hold") {
      if (!has_value) {
        return {std::nullopt, arg + " needs a value"};
      }
      const std::string& value = args[++i];
      if (arg == "--config") {
        options.config_path = value;
      } else if (arg == "--interface") {
        options.interface = value;
      } else if (arg == "--trace") {
        options.trace_path = value;
      } else if (arg == "--scenario") {
        options.scenario_path = value;
      } else if (arg == "--truth") {
        options.truth_path = value;
      } else if (arg == "--hold") {
        char* end = nullptr;
        options.hold_s = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || !std::isfinite(options.hold_s) ||
            options.hold_s < 0.0) {
          return {std::nullopt, "--hold " + value + " is not a number of seconds >= 0"};
        }
      } else {
        char* end = nullptr;
        options.duration_s = std::strtod(value.c_str(), &end);
        if (end == value.c_str() || *end != '\0' || !std::isfinite(options.duration_s) ||
            options.duration_s < 0.0) {
          return {std::nullopt, "--duration " + value + " is not a number of seconds >= 0"};
        }
      }
    } else {
      return {std::nullopt, "unknown argument " + arg};
    }
  }
  if (!options.help && options.config_path.empty()) {
    return {std::nullopt, "--config FILE is required"};
  }
  return {options, ""};
}

}  // namespace qrecover::emu
