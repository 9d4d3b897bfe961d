#include "tests/support/ShippedFiles.hpp"

#include "config/ShippedConfigFile.hpp"

namespace qrecover::testing {

std::string shippedGuardTableToml() {
  const auto table = config::shippedConfigFile().parent_path() / "guard_recovery.qrt";
  return "[reachability]\nguard_table = \"" + table.string() + "\"\n";
}

}  // namespace qrecover::testing
