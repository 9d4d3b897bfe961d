#pragma once
// Writes a solved value grid as a guard table (GuardTableFormat.hpp).
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tools/reach/GuardTableFormat.hpp"
#include "tools/reach/Solver.hpp"

namespace qrecover::reach {

struct GuardTableInfo {
  std::string system;   ///< < 32 bytes
  std::string problem;  ///< < 32 bytes
  /// (name < 40 bytes, value), at most kGuardTableMaxParameters.
  std::vector<std::pair<std::string, double>> parameters;
};

/// The file's bytes: header then payload. Throws std::invalid_argument when a name is too long,
/// there are too many parameters, or the value count does not match the grid.
template <class Real>
std::vector<std::byte> encodeGuardTable(const Grid& grid, const Problem<Real>& problem,
                                        const SolverOptions& options,
                                        const Solution<Real>& solution, const GuardTableInfo& info);

/// Writes encodeGuardTable(...) to `path` atomically (temporary file, then rename). Throws
/// std::runtime_error on an I/O failure.
void writeGuardTableFile(const std::filesystem::path& path, const std::vector<std::byte>& bytes);

extern template std::vector<std::byte> encodeGuardTable<float>(const Grid&, const Problem<float>&,
                                                               const SolverOptions&,
                                                               const Solution<float>&,
                                                               const GuardTableInfo&);
extern template std::vector<std::byte> encodeGuardTable<double>(const Grid&, const Problem<double>&,
                                                                const SolverOptions&,
                                                                const Solution<double>&,
                                                                const GuardTableInfo&);

}  // namespace qrecover::reach
