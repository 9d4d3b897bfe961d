#pragma once
// qrecover-emu --trace: every change of an emulated ESC's output, as the VM and systemd tests
// read it back (columns time_ns,node_id,esc_index,output,reason; tools/emulator/TraceWriter).
#include <cstdint>
#include <string>
#include <vector>

namespace qrecover::testing {

struct EscTraceLine {
  std::int64_t time_ns = 0;  ///< the emulator's CLOCK_MONOTONIC at the change [ns]
  int node = 0;              ///< the ESC's DroneCAN node id
  int output = 0;            ///< the new output command (0 stopped)
  std::string reason;        ///< "command", "disarmed", "timeout" or "reboot"
};

/// The trace at `path` in file order; empty if it cannot be read.
std::vector<EscTraceLine> readEscTrace(const std::string& path);

}  // namespace qrecover::testing
