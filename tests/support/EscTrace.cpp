#include "tests/support/EscTrace.hpp"

#include "tests/support/CsvTable.hpp"

namespace qrecover::testing {

std::vector<EscTraceLine> readEscTrace(const std::string& path) {
  const CsvTable trace = CsvTable::read(path);
  if (trace.rows() == 0) {
    return {};
  }
  const std::size_t time = trace.column("time_ns");
  const std::size_t node = trace.column("node_id");
  const std::size_t output = trace.column("output");
  const std::size_t reason = trace.column("reason");
  std::vector<EscTraceLine> lines;
  lines.reserve(trace.rows());
  for (std::size_t row = 0; row < trace.rows(); ++row) {
    lines.push_back({trace.integer(row, time), static_cast<int>(trace.integer(row, node)),
                     static_cast<int>(trace.integer(row, output)), trace.text(row, reason)});
  }
  return lines;
}

}  // namespace qrecover::testing
