#include "tools/reach/GuardTableWriter.hpp"

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <type_traits>

namespace qrecover::reach {
namespace {

void copyName(char* out, std::size_t capacity, std::string_view name, const char* what) {
  if (name.size() >= capacity) {
    throw std::invalid_argument(std::string("guard table: ") + what + " '" + std::string(name) +
                                "' longer than " + std::to_string(capacity - 1) + " bytes");
  }
  std::memset(out, 0, capacity);
  std::memcpy(out, name.data(), name.size());
}

std::uint32_t senseBit(Sense sense, std::uint32_t bit) {
  return sense == Sense::kMaximize ? bit : 0U;
}

}  // namespace

template <class Real>
std::vector<std::byte> encodeGuardTable(const Grid& grid, const Problem<Real>& problem,
                                        const SolverOptions& options,
                                        const Solution<Real>& solution,
                                        const GuardTableInfo& info) {
  if (solution.value.size() != grid.totalNodes()) {
    throw std::invalid_argument("guard table: the value does not match the grid");
  }
  if (info.parameters.size() > kGuardTableMaxParameters) {
    throw std::invalid_argument("guard table: more than 32 parameters");
  }
  GuardTableHeader header;
  std::memset(&header, 0, sizeof header);  // every byte defined, padding-free or not
  std::memcpy(header.magic, kGuardTableMagic, sizeof header.magic);
  header.version = kGuardTableVersion;
  header.headerBytes = static_cast<std::uint32_t>(sizeof header);
  header.dims = static_cast<std::uint32_t>(grid.dims());
  header.valueType = static_cast<std::uint32_t>(
      std::is_same_v<Real, float> ? GuardValueType::kFloat32 : GuardValueType::kFloat64);
  header.setKind = static_cast<std::uint32_t>(problem.kind == SetKind::kReachableTube
                                                  ? GuardSetKind::kReachableTube
                                                  : GuardSetKind::kReachableSet);
  header.roles = senseBit(problem.roles.control, kGuardControlMaximizes) |
                 senseBit(problem.roles.disturbance, kGuardDisturbanceMaximizes);
  header.signConvention = static_cast<std::uint32_t>(GuardSignConvention::kInsideNonPositive);
  header.scheme = static_cast<std::uint32_t>(options.scheme);
  header.dissipation = static_cast<std::uint32_t>(options.dissipation);
  header.rungeKuttaOrder = static_cast<std::uint32_t>(options.rungeKuttaOrder);
  header.parameterCount = static_cast<std::uint32_t>(info.parameters.size());
  for (std::size_t d = 0; d < grid.dims(); ++d) {
    header.nodes[d] = grid.nodes(d);
    header.min[d] = grid.dimension(d).min;
    header.max[d] = grid.dimension(d).max;
    if (grid.periodic(d)) {
      header.periodicMask |= 1U << d;
    }
  }
  header.horizon_s = problem.horizon_s;
  header.timeReached_s = solution.time_s;
  header.cfl = options.cfl;
  header.steps = solution.steps;
  copyName(header.system, sizeof header.system, info.system, "system name");
  copyName(header.problem, sizeof header.problem, info.problem, "problem name");
  for (std::size_t i = 0; i < info.parameters.size(); ++i) {
    copyName(header.parameters[i].name, sizeof header.parameters[i].name, info.parameters[i].first,
             "parameter name");
    header.parameters[i].value = info.parameters[i].second;
  }
  const std::size_t payload = solution.value.size() * sizeof(Real);
  header.payloadBytes = payload;
  header.payloadChecksum = fnv1a64(solution.value.data(), payload);
  header.headerChecksum = guardHeaderChecksum(header);

  std::vector<std::byte> bytes(sizeof header + payload);
  std::memcpy(bytes.data(), &header, sizeof header);
  std::memcpy(bytes.data() + sizeof header, solution.value.data(), payload);
  return bytes;
}

void writeGuardTableFile(const std::filesystem::path& path, const std::vector<std::byte>& bytes) {
  const std::filesystem::path temporary = path.string() + ".tmp";
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    throw std::runtime_error("guard table: cannot create " + temporary.string() + ": " +
                             std::strerror(errno));
  }
  const std::size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
  const bool flushed = std::fflush(file) == 0;
  const bool closed = std::fclose(file) == 0;
  if (written != bytes.size() || !flushed || !closed) {
    std::remove(temporary.c_str());
    throw std::runtime_error("guard table: cannot write " + temporary.string());
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::remove(temporary.c_str());
    throw std::runtime_error("guard table: cannot rename to " + path.string() + ": " +
                             error.message());
  }
}

template std::vector<std::byte> encodeGuardTable<float>(const Grid&, const Problem<float>&,
                                                        const SolverOptions&,
                                                        const Solution<float>&,
                                                        const GuardTableInfo&);
template std::vector<std::byte> encodeGuardTable<double>(const Grid&, const Problem<double>&,
                                                         const SolverOptions&,
                                                         const Solution<double>&,
                                                         const GuardTableInfo&);

}  // namespace qrecover::reach
