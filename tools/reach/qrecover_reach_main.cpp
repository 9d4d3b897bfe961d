// qrecover-reach: solves one of the standard reachability problems (Problems.hpp) and writes
// the value grid as a guard table (GuardTableFormat.hpp); or, with --config, computes the
// quadrotor's recovery sets from a qrecoverd.toml and writes the daemon's guard table
// (RecoverySets.hpp, docs/REACHABILITY.md).
//
//   qrecover-reach --problem NAME [--out FILE] [--threads N] [--precision float|double]
//                  [--scheme first|eno2|weno5] [--dissipation global|local] [--rk 1|2|3]
//                  [--cfl X] [--horizon T] [--converge RATE] [--list]
//   qrecover-reach --config FILE [--out TABLE] [--png FILE] [--no-idling] [--threads N]
//       TABLE defaults to the config's reachability.guard_table (relative: next to FILE).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include "config/ConfigLoader.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/reach/GuardTableWriter.hpp"
#include "tools/reach/Problems.hpp"
#include "tools/reach/RecoverySets.hpp"

namespace {

using namespace qrecover::reach;

struct Options {
  std::string problem;
  std::string out;
  std::size_t threads = 1;
  bool single = true;
  SolverOptions solver;
  double horizon = 0.0;
  std::string config;  // --config: the recovery sets of this qrecoverd.toml
  std::string png;
  bool idling = true;
};

const char* const kUsage =
    "usage: qrecover-reach --problem NAME [--out FILE] [--threads N] [--precision float|double]\n"
    "                      [--scheme first|eno2|weno5] [--dissipation global|local] [--rk 1|2|3]\n"
    "                      [--cfl X] [--horizon T] [--converge RATE] | --list\n"
    "       qrecover-reach --config FILE [--out TABLE] [--png FILE] [--no-idling] [--threads N]\n";

// The solver's options; the names of --scheme and --dissipation into `scheme` and `dissipation`.
void addSolverOptions(CLI::App& app, Options& o, std::string& scheme, std::string& dissipation) {
  app.add_option("--scheme", scheme)->check(CLI::IsMember({"first", "eno2", "weno5"}));
  app.add_option("--dissipation", dissipation)->check(CLI::IsMember({"global", "local"}));
  app.add_option("--rk", o.solver.rungeKuttaOrder);
  app.add_option("--cfl", o.solver.cfl);
  app.add_option("--horizon", o.horizon);
  app.add_option("--converge", o.solver.convergenceRate);
}

void applySolverNames(const std::string& scheme, const std::string& dissipation, Options& o) {
  const std::map<std::string, Scheme> schemes{
      {"first", Scheme::kUpwindFirst}, {"eno2", Scheme::kEno2}, {"weno5", Scheme::kWeno5}};
  if (!scheme.empty()) {
    o.solver.scheme = schemes.at(scheme);
  }
  if (!dissipation.empty()) {
    o.solver.dissipation = dissipation == "global" ? Dissipation::kGlobal : Dissipation::kLocal;
  }
}

// The command line into `o`; the exit status when the program is not to go on (--list too).
std::optional<int> parseCommandLine(int argc, char** argv, Options& o) {
  o.threads = std::max(1U, std::thread::hardware_concurrency());
  bool list = false;
  bool no_idling = false;
  std::string precision = "float";
  std::string scheme;
  std::string dissipation;
  CLI::App app{"qrecover-reach"};
  app.add_flag("--list", list);
  app.add_option("--config", o.config);
  app.add_option("--png", o.png);
  app.add_flag("--no-idling", no_idling);
  app.add_option("--problem", o.problem);
  app.add_option("--out", o.out);
  app.add_option("--threads", o.threads)->check(qrecover::cli::within(1, 256));
  app.add_option("--precision", precision)->check(CLI::IsMember({"float", "double"}));
  addSolverOptions(app, o, scheme, dissipation);
  qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  if (parsed.outcome == qrecover::cli::Outcome::kRun && list) {
    for (const char* name : kProblemNames) {
      std::printf("%s\n", name);
    }
    return 0;
  }
  if (parsed.outcome == qrecover::cli::Outcome::kRun && o.problem.empty() == o.config.empty()) {
    parsed = {qrecover::cli::Outcome::kBad,
              "one of --problem (--list names them) or --config is required"};
  }
  if (parsed.outcome == qrecover::cli::Outcome::kRun) {
    applySolverNames(scheme, dissipation, o);
  }
  o.idling = !no_idling;
  o.single = precision == "float";
  o.solver.threads = o.threads;
  return qrecover::cli::stopStatus(parsed, "qrecover-reach", kUsage);
}

template <class Real>
int run(const Options& o) {
  ProblemSetup<Real> setup = problemByName<Real>(o.problem);
  if (o.horizon > 0.0) {
    setup.problem.horizon_s = o.horizon;
  }
  const Grid& grid = *setup.grid;
  std::printf("problem %s: %zu-D grid", setup.name.c_str(), grid.dims());
  for (std::size_t d = 0; d < grid.dims(); ++d) {
    std::printf("%s%zu", d == 0 ? " " : " x ", grid.nodes(d));
  }
  std::printf(" = %zu nodes, %s, %zu thread(s), horizon %.3f s\n", grid.totalNodes(),
              o.single ? "float" : "double", o.threads, setup.problem.horizon_s);
  const std::size_t bytes =
      memoryEstimateBytes<Real>(grid, o.solver, !setup.problem.obstacle.empty());
  std::printf("memory estimate: %.2f MiB\n", static_cast<double>(bytes) / (1024.0 * 1024.0));
  const auto start = std::chrono::steady_clock::now();
  const Solution<Real> solution = solve(setup.problem, o.solver);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("steps %zu (CFL step %.6g s), reached t = %.6g s%s, %.4f s, %.3g node updates/s\n",
              solution.steps, solution.cflStep_s, solution.time_s,
              solution.converged ? " (converged)" : "", seconds,
              static_cast<double>(solution.steps * grid.totalNodes()) / seconds);
  if (!o.out.empty()) {
    GuardTableInfo info{setup.system, setup.name, {}};
    writeGuardTableFile(o.out, encodeGuardTable(grid, setup.problem, o.solver, solution, info));
    std::printf("wrote %s\n", o.out.c_str());
  }
  return EXIT_SUCCESS;
}

int runRecovery(const Options& o) {
  const qrecover::config::LoadResult loaded = qrecover::config::loadFile(o.config);
  if (!loaded.ok()) {
    for (const auto& error : loaded.errors) {
      std::fprintf(stderr, "%s\n", error.toString().c_str());
    }
    return EXIT_FAILURE;
  }
  const qrecover::config::Config& config = *loaded.config;
  std::string out = o.out;
  if (out.empty()) {
    const std::filesystem::path table(config.reachability.guard_table);
    out = (table.is_absolute() ? table : std::filesystem::path(o.config).parent_path() / table)
              .string();
  }
  std::printf("recovery sets of %s, %zu thread(s)\n", o.config.c_str(), o.threads);
  const RecoverySets sets = computeRecoverySets(config, o.threads, o.idling);
  std::printf("%s", describeRecoverySets(sets).c_str());
  writeGuardTableFile(out, sets.table);
  std::printf("wrote %s (%zu bytes)\n", out.c_str(), sets.table.size());
  if (!o.png.empty()) {
    writePng(o.png, plotRecoverySets(sets, 3));
    std::printf("wrote %s\n", o.png.c_str());
  }
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    Options o;
    if (const std::optional<int> status = parseCommandLine(argc, argv, o)) {
      return *status;
    }
    if (!o.config.empty()) {
      return runRecovery(o);
    }
    return o.single ? run<float>(o) : run<double>(o);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-reach: %s\n", error.what());
    return EXIT_FAILURE;
  }
}
