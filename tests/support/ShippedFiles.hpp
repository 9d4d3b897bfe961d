#pragma once
// The shipped files of the source tree, for tests that write a config of their own in a scratch
// folder: a relative guard table resolves beside the config, so such a config names the
// shipped table by its absolute path, as a vehicle with its table elsewhere would.
#include <string>

namespace qrecover::testing {

/// "[reachability]\nguard_table = \"<source>/config/guard_recovery.qrt\"\n".
std::string shippedGuardTableToml();

}  // namespace qrecover::testing
