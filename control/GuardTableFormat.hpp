#pragma once
// The guard table file: one value grid computed by qrecover-reach, as the daemon's loader reads
// it. Shared by the writer (tools/reach/GuardTableWriter) and the loader (control/GuardTable), so
// it lives here in control/ (the daemon never links tools/reach), is header-only, depends on
// nothing but the standard library, and allocates nothing.
//
// Layout (all little-endian, no padding anywhere, see tools/reach/README.md, "Guard table format"):
//   GuardTableHeader      sizeof = 1864 bytes, version 1
//   payload               value of every node, grid storage order (C order: the last dimension
//                         contiguous), float32 or float64 per valueType, payloadBytes long
// The header's checksum covers every header byte before the headerChecksum field; the payload
// checksum covers the payload. Both are FNV-1a 64 (fnv1a64 below).
//
// The grid is described as the solver's Grid: for dimension d, nodes[d] nodes from min[d];
// non-periodic: spacing (max - min)/(nodes - 1), both ends are nodes; periodic (bit d of
// periodicMask): spacing (max - min)/nodes, max is min again. A lookup outside [min, max] of a
// non-periodic dimension is outside the set.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace qrecover::control {

inline constexpr char kGuardTableMagic[8] = {'Q', 'R', 'G', 'U', 'A', 'R', 'D', '\0'};
inline constexpr std::uint32_t kGuardTableVersion = 1;
inline constexpr std::size_t kGuardTableMaxDims = 6;
inline constexpr std::size_t kGuardTableMaxParameters = 32;
inline constexpr std::size_t kGuardTableNameBytes = 32;

enum class GuardValueType : std::uint32_t { kFloat32 = 1, kFloat64 = 2 };
enum class GuardSetKind : std::uint32_t { kReachableSet = 1, kReachableTube = 2 };
/// Which side of zero is the set.
enum class GuardSignConvention : std::uint32_t {
  kInsideNonPositive = 1,  ///< the set is {V <= 0} (the solver's convention)
};
/// Bits of GuardTableHeader::roles.
inline constexpr std::uint32_t kGuardControlMaximizes = 1U << 0;      ///< else minimizes
inline constexpr std::uint32_t kGuardDisturbanceMaximizes = 1U << 1;  ///< else minimizes

/// One named number the set was computed for: a gain, an airframe parameter, a bound. The
/// loader compares them with the running config by name.
struct GuardTableParameter {
  char name[40];  ///< NUL-terminated, e.g. "recovery.kp_tilt"
  double value;   ///< in the unit the config uses for that name
};

struct GuardTableHeader {
  char magic[8];                 ///< kGuardTableMagic
  std::uint32_t version;         ///< kGuardTableVersion
  std::uint32_t headerBytes;     ///< sizeof(GuardTableHeader)
  std::uint32_t dims;            ///< 1 .. kGuardTableMaxDims
  std::uint32_t valueType;       ///< GuardValueType
  std::uint32_t setKind;         ///< GuardSetKind
  std::uint32_t roles;           ///< kGuardControlMaximizes | kGuardDisturbanceMaximizes bits
  std::uint32_t signConvention;  ///< GuardSignConvention
  std::uint32_t scheme;          ///< 0 first order, 1 ENO2, 2 WENO5 (informative)
  std::uint32_t dissipation;     ///< 0 global, 1 local Lax-Friedrichs (informative)
  std::uint32_t rungeKuttaOrder;
  std::uint32_t parameterCount;             ///< used entries of parameters
  std::uint32_t reserved0;                  ///< 0
  std::uint64_t nodes[kGuardTableMaxDims];  ///< node count per dimension, 0 beyond dims
  double min[kGuardTableMaxDims];           ///< [state unit]
  double max[kGuardTableMaxDims];           ///< [state unit]
  std::uint32_t periodicMask;               ///< bit d: dimension d is periodic
  std::uint32_t reserved1;                  ///< 0
  double horizon_s;                         ///< requested horizon [s]
  double timeReached_s;                     ///< time the solve reached (< horizon: converged)
  double cfl;
  std::uint64_t steps;
  char system[kGuardTableNameBytes];   ///< NUL-terminated system name, e.g. "air3d"
  char problem[kGuardTableNameBytes];  ///< NUL-terminated set name, e.g. "recovery_capture_roll"
  GuardTableParameter parameters[kGuardTableMaxParameters];
  std::uint64_t payloadBytes;     ///< product of nodes x value size
  std::uint64_t payloadChecksum;  ///< fnv1a64 of the payload
  std::uint64_t headerChecksum;   ///< fnv1a64 of the header bytes before this field
};

static_assert(std::is_trivially_copyable_v<GuardTableHeader>);
static_assert(std::is_standard_layout_v<GuardTableHeader>);
static_assert(sizeof(GuardTableParameter) == 48);
static_assert(sizeof(GuardTableHeader) == 1864, "the format has no padding; keep it so");
static_assert(offsetof(GuardTableHeader, headerChecksum) == sizeof(GuardTableHeader) - 8);
static_assert(std::endian::native == std::endian::little,
              "the format is little-endian and read in place");

/// FNV-1a 64-bit over `size` bytes, continuing from `hash` (start: the offset basis).
constexpr std::uint64_t kFnv1a64Basis = 0xcbf29ce484222325ULL;
inline std::uint64_t fnv1a64(const void* data, std::size_t size,
                             std::uint64_t hash = kFnv1a64Basis) noexcept {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

/// The checksum a header must carry in headerChecksum.
inline std::uint64_t guardHeaderChecksum(const GuardTableHeader& header) noexcept {
  return fnv1a64(&header, offsetof(GuardTableHeader, headerChecksum));
}

}  // namespace qrecover::control
