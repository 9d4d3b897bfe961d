// The same value bit for bit whatever the thread count: the partition into slabs is fixed by
// the grid, and the only reductions (max) are exact.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstring>
#include <vector>

#include "tools/reach/GuardTableWriter.hpp"
#include "tools/reach/Problems.hpp"
#include "tools/reach/Solver.hpp"

namespace qrecover::reach {
namespace {

template <class Real>
std::vector<std::byte> tableWith(ProblemSetup<Real> setup, std::size_t threads) {
  setup.options.threads = threads;
  const Solution<Real> solution = solve(setup.problem, setup.options);
  return encodeGuardTable(*setup.grid, setup.problem, setup.options, solution,
                          {setup.system, setup.name, {{"threads_do_not_matter", 1.0}}});
}

template <class Real, class Make>
void expectSameForOneTwoThreeThreads(Make make) {
  const auto one = tableWith<Real>(make(), 1);
  const auto two = tableWith<Real>(make(), 2);
  const auto three = tableWith<Real>(make(), 3);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_EQ(one.size(), three.size());
  EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size()), 0);
  EXPECT_EQ(std::memcmp(one.data(), three.data(), one.size()), 0);
}

TEST(DeterminismTest, Air3dFloatSameForAnyThreadCount) {
  expectSameForOneTwoThreeThreads<float>([] {
    auto setup = air3d<float>(26, 20, 25);
    setup.problem.horizon_s = 0.5;
    return setup;
  });
}

TEST(DeterminismTest, DoubleIntegratorDoubleLocalDissipationSameForAnyThreadCount) {
  expectSameForOneTwoThreeThreads<double>([] {
    auto setup = doubleIntegratorTtr<double>(61);
    setup.problem.horizon_s = 0.5;
    setup.options.dissipation = Dissipation::kLocal;
    return setup;
  });
}

TEST(DeterminismTest, ReachAvoidWithConvergenceStopSameForAnyThreadCount) {
  expectSameForOneTwoThreeThreads<double>([] {
    auto setup = braking<double>(1.0, 0.5, 3.0, 41, 81);
    setup.problem.obstacle = setup.grid->template sample<double>(
        [](const auto& x) { return std::hypot(x[0] - 0.2, x[1] - 0.4) - 0.1; });
    setup.options.convergenceRate = 1e-4;
    return setup;
  });
}

// A run that differs only in its result must differ in the table: the comparison above can fail.
TEST(DeterminismTest, DifferentHorizonsGiveDifferentTables) {
  auto a = air3d<float>(26, 20, 25);
  a.problem.horizon_s = 0.5;
  auto b = air3d<float>(26, 20, 25);
  b.problem.horizon_s = 0.4;
  const auto ta = tableWith<float>(std::move(a), 2);
  const auto tb = tableWith<float>(std::move(b), 2);
  ASSERT_EQ(ta.size(), tb.size());
  EXPECT_NE(std::memcmp(ta.data(), tb.data(), ta.size()), 0);
}

}  // namespace
}  // namespace qrecover::reach
