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
#include <string>
#include <thread>

#include "config/ConfigLoader.hpp"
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

[[noreturn]] void usage(const std::string& error) {
  std::fprintf(stderr,
               "qrecover-reach: %s\n"
               "usage: qrecover-reach --problem NAME [--out FILE] [--threads N] "
               "[--precision float|double] [--scheme first|eno2|weno5] "
               "[--dissipation global|local] [--rk 1|2|3] [--cfl X] [--horizon T] "
               "[--converge RATE] | --list\n"
               "       qrecover-reach --config FILE [--out TABLE] [--png FILE] [--no-idling] "
               "[--threads N]\n",
               error.c_str());
  std::exit(2);
}

double number(const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    usage(std::string("not a number: ") + text);
  }
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  o.threads = std::max(1U, std::thread::hardware_concurrency());
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has = i + 1 < argc;
    if (arg == "--list") {
      for (const char* name : kProblemNames) {
        std::printf("%s\n", name);
      }
      std::exit(0);
    } else if (arg == "--config" && has) {
      o.config = argv[++i];
    } else if (arg == "--png" && has) {
      o.png = argv[++i];
    } else if (arg == "--no-idling") {
      o.idling = false;
    } else if (arg == "--problem" && has) {
      o.problem = argv[++i];
    } else if (arg == "--out" && has) {
      o.out = argv[++i];
    } else if (arg == "--threads" && has) {
      const double t = number(argv[++i]);
      if (t < 1 || t > 256) {
        usage("--threads 1..256");
      }
      o.threads = static_cast<std::size_t>(t);
    } else if (arg == "--precision" && has) {
      const std::string p = argv[++i];
      if (p != "float" && p != "double") {
        usage("--precision float|double");
      }
      o.single = p == "float";
    } else if (arg == "--scheme" && has) {
      const std::string s = argv[++i];
      if (s == "first") {
        o.solver.scheme = Scheme::kUpwindFirst;
      } else if (s == "eno2") {
        o.solver.scheme = Scheme::kEno2;
      } else if (s == "weno5") {
        o.solver.scheme = Scheme::kWeno5;
      } else {
        usage("--scheme first|eno2|weno5");
      }
    } else if (arg == "--dissipation" && has) {
      const std::string s = argv[++i];
      if (s != "global" && s != "local") {
        usage("--dissipation global|local");
      }
      o.solver.dissipation = s == "global" ? Dissipation::kGlobal : Dissipation::kLocal;
    } else if (arg == "--rk" && has) {
      o.solver.rungeKuttaOrder = static_cast<int>(number(argv[++i]));
    } else if (arg == "--cfl" && has) {
      o.solver.cfl = number(argv[++i]);
    } else if (arg == "--horizon" && has) {
      o.horizon = number(argv[++i]);
    } else if (arg == "--converge" && has) {
      o.solver.convergenceRate = number(argv[++i]);
    } else {
      usage("unexpected argument " + arg);
    }
  }
  if (o.problem.empty() == o.config.empty()) {
    usage("one of --problem (--list names them) or --config is required");
  }
  o.solver.threads = o.threads;
  return o;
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
    const Options o = parse(argc, argv);
    if (!o.config.empty()) {
      return runRecovery(o);
    }
    return o.single ? run<float>(o) : run<double>(o);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-reach: %s\n", error.what());
    return EXIT_FAILURE;
  }
}
