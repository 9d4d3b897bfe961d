#pragma once
// The recovery automaton's modes and causes (control/FlightModes.hpp), on their own so that the
// loop's records can carry them without the automaton's dependencies.
#include <cstddef>
#include <cstdint>

namespace qrecover::control {

enum class FlightMode : std::uint8_t { kNormal, kCollision, kIdling, kRecovery };
inline constexpr std::size_t kFlightModeCount = 4;

/// Why a mode changed.
enum class ModeCause : std::uint8_t {
  kNone,
  kCollisionDetected,  ///< the detector fired (NORMAL or RECOVERY -> COLLISION)
  kContactEnded,       ///< COLLISION left once the impact's residual fell back
  kCollisionTimeout,   ///< COLLISION left after collision_max_s although contact went on
  kGuardHolds,         ///< IDLING -> RECOVERY: contact over and inside the capture set
  kIdlingTimeout,      ///< IDLING -> RECOVERY after idling_timeout_s
  kTargetReached,      ///< RECOVERY -> NORMAL: in the target set for the dwell
  kReset,              ///< back to NORMAL because the vehicle was (re)armed
  kResumed,            ///< RECOVERY straight away: a restarted daemon took over in flight
  kBeyondGrid,         ///< IDLING -> RECOVERY: contact over, a rate beyond the guard's grid
  kPinned,             ///< RECOVERY -> RECOVERY, levering: pressed still into the wall
  kOffTheWall,         ///< levering -> RECOVERY: the lean toward the wall below the release
  kLeverTimeout,       ///< levering -> RECOVERY after pinned_lever_max_s
};

const char* toString(FlightMode mode) noexcept;
const char* toString(ModeCause cause) noexcept;

}  // namespace qrecover::control
