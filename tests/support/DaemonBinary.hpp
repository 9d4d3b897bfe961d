#pragma once
// Which qrecoverd a test runs: the flight binary (QRECOVERD_PATH), unless its arguments use one
// of the --test-only-* options, which only qrecoverd-test-hooks has (QRECOVERD_TEST_HOOKS_PATH,
// defined where the build has QRECOVER_TEST_HOOKS, as tools/test's does).
#include <algorithm>
#include <string>
#include <vector>

namespace qrecover::testing {

inline bool usesTestHooks(const std::vector<std::string>& args) {
  return std::any_of(args.begin(), args.end(),
                     [](const std::string& arg) { return arg.rfind("--test-only-", 0) == 0; });
}

#ifdef QRECOVERD_PATH
inline std::string daemonBinaryFor([[maybe_unused]] const std::vector<std::string>& args) {
#ifdef QRECOVERD_TEST_HOOKS_PATH
  if (usesTestHooks(args)) {
    return QRECOVERD_TEST_HOOKS_PATH;
  }
#endif
  return QRECOVERD_PATH;
}
#endif

}  // namespace qrecover::testing

/// In a test that needs the hooks: skipped (which tools/test counts as a failure) in a build
/// without them.
#ifdef QRECOVERD_TEST_HOOKS_PATH
#define QRECOVER_REQUIRE_TEST_HOOKS() (void)0
#else
#define QRECOVER_REQUIRE_TEST_HOOKS() \
  GTEST_SKIP() << "needs qrecoverd-test-hooks: configure with -DQRECOVER_TEST_HOOKS=ON"
#endif
