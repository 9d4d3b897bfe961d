#include "tools/emulator/EmuOptions.hpp"

#include "tools/cli/CommandLine.hpp"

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
  CLI::App app{"qrecover-emu"};
  app.add_option("--config", options.config_path)->required();
  app.add_option("--interface", options.interface);
  app.add_option("--duration", options.duration_s)->check(cli::atLeast(0.0));
  app.add_flag("--log-status", options.log_status);
  app.add_option("--trace", options.trace_path);
  app.add_flag("--resume-after-timeout", options.resume_after_timeout);
  app.add_option("--scenario", options.scenario_path);
  app.add_option("--truth", options.truth_path);
  app.add_flag("!--no-imu", options.imu);
  app.add_flag("--open-loop", options.open_loop);
  app.add_option("--hold", options.hold_s)->check(cli::atLeast(0.0));
  const cli::Parsed parsed = cli::parse(app, args);
  if (parsed.outcome == cli::Outcome::kBad) {
    return {std::nullopt, parsed.error};
  }
  options.help = parsed.outcome == cli::Outcome::kHelp;
  return {options, ""};
}

}  // namespace qrecover::emu
