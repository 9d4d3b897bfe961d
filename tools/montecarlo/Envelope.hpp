#pragma once
// The Monte Carlo envelope of the collision-recovery strategy: what one sample of the
// sweep is, how it is drawn, and the scenario it flies.
//
// The flight is the paper's (§5, tools/emulator/scenarios/wall_2p0.toml): level flight 2 m above
// the ground toward the wall x = 1 m (outward normal -x), held still while the daemon comes up,
// then released at the sample's velocity. Two sets of ranges (EnvelopeRanges): the imperfect
// vehicle (the default) and the nominal one (the envelope before the vehicle's own errors were
// drawn: 0.5-3 m/s, rings in the rotor plane, nominal motors, mass and CG). Swept (uniform unless
// said):
//   speed_m_s        0.5 .. 4.0 m/s (nominal: 0.5 .. 3.0), the release speed (no position
//                    control: the impact speed)
//   incidence_deg    0 .. 45 deg, the angle between the velocity and the wall's inward normal
//                    (+x), rotated in the horizontal plane toward +y or -y (sign drawn)
//   rotor_plane_z_m  -0.06 .. -0.02 m: the rotor plane 2 to 6 cm above the CG. In the nominal
//                    ranges the bumper rings lie in it, so this is also the hit height.
//   hit_height_m     -0.05 .. +0.10 m (imperfect vehicle): the HIT HEIGHT, the bumper rings'
//                    height above the true CG (negative: below it), the lever arm at which the
//                    wall's push rolls the vehicle (plant: physics.contact.ring_z_m). Nominal:
//                    -rotor_plane_z_m. The controller's model (config::Airframe) has no such
//                    parameter; only the plant changes.
//   yaw_deg          45 .. 135 deg, the heading, which says WHICH BUMPER LEADS: at 90 deg (nose
//                    east, the paper's) the two left rings hit together; toward 45 deg the
//                    front-left ring (motor 3) and toward 135 deg the rear-left ring (motor 2)
//                    leads alone, a corner hit. With the X quad's 90 deg symmetry this range
//                    holds every distinct orientation of the frame against the wall.
//   lead_s           0.05 .. 0.2 s: the time from the release to the impact; the start gap along
//                    the wall normal is speed cos(incidence) lead_s ([impact] gap_m).
// Dispersed, the physics the daemon does not know exactly (the controller keeps the nominal
// config::Airframe):
//   stiffness        k, log-uniform 1.2e4 .. 4.8e4 N/m (x0.5 .. x2 of the nominal 2.4e4: no
//                    published bumper values exist, Contact.hpp)
//   restitution      e, 0.3 .. 0.7
//   friction         mu, 0.05 .. 0.3 (a smooth wall to dry nylon on wood)
//   inertia          each principal moment x 0.85 .. 1.15, independently
//   motor time constants, up and down, each x 0.7 .. 1.3, independently
//   imu_odr_error_ppm  -1000 .. +1000 ppm: SENSING LATENCY. The plant has no latency knob: the
//                    IMU's samples reach the loop in the cycle they are taken. What varies on the
//                    bench is the phase between the sensor's own clock and the loop's: with the
//                    ODR error it drifts by up to 1.5 ms (more than one 1 ms period) between the
//                    IMU's bring-up and the impact, so over the sweep the age of the sample the
//                    loop reads at the impact spreads over 0 .. 1 ms.
//   imu_seed         the IMU model's noise.
// The vehicle's own errors (imperfect vehicle only; nominal: none), drawn last:
//   weak_motor       which motor (1..4, uniform) is weak, and weak_motor_scale 0.75 .. 1.0 its
//                    thrust / nominal (plant: physics.motor_thrust_scale)
//   mass_scale       0.85 .. 1.15: the plant's mass / the config's (config unchanged)
//   cg_offset_m      each axis -0.01 .. +0.01 m: the CG from the frame's centre (body FRD); the
//                    hit height above stays relative to this true CG
// The free-air (no-collision) runs fly the same draws with no wall and no ground; every second
// one is released AGGRESSIVELY: roll and pitch each -60 .. 60 deg, body rates each
// -720 .. 720 deg/s (the normal controller's hardest catch).
//
// Sampling is deterministic and independent of the thread count: run i draws from its own
// std::mt19937_64 seeded from (base seed, stream, i), and the uniforms are taken from the
// engine's 64-bit output directly (53 bits per double), not through std::uniform_real_distribution,
// whose algorithm the standard leaves to the library.
#include <array>
#include <cstdint>

#include "config/Config.hpp"
#include "tools/plant/Scenario.hpp"

namespace qrecover::montecarlo {

/// The ranges the draws take (EnvelopeSample's fields; the stream's draws are the same for both,
/// only mapped to these ranges, so the nominal set reproduces the draws made before the vehicle's
/// errors existed).
struct EnvelopeRanges {
  double min_speed_m_s = 0.5;
  double max_speed_m_s = 4.0;
  double min_weak_motor_scale = 0.75;  ///< the weak motor's thrust / nominal, lower end
  double min_mass_scale = 0.85;
  double max_mass_scale = 1.15;
  double max_cg_offset_m = 0.01;  ///< per axis, +-
  bool hit_height_drawn = true;   ///< false: the rings in the rotor plane
  double min_hit_height_m = -0.05;
  double max_hit_height_m = 0.10;

  /// The default: one motor weak, mass and CG off, hits from 5 cm below to 10 cm above the CG,
  /// 0.5 - 4 m/s.
  static EnvelopeRanges imperfectVehicle() { return {}; }
  /// The nominal airframe: 0.5 - 3 m/s, rings in the rotor plane 2 - 6 cm above the CG.
  static EnvelopeRanges nominalVehicle();
};

/// One drawn flight: the swept conditions and the dispersed physics.
struct EnvelopeSample {
  std::uint64_t index = 0;         ///< run index in its stream
  double speed_m_s = 2.0;          ///< release speed [m/s], [0.5, 4.0]
  double incidence_deg = 0.0;      ///< velocity from the wall normal, signed [deg], [-45, 45]
  double rotor_plane_z_m = -0.04;  ///< hit height: rotor plane z in FRD [m], [-0.06, -0.02]
  double yaw_deg = 90.0;           ///< heading [deg], [45, 135]
  double lead_s = 0.1;             ///< release to impact [s], [0.05, 0.2]
  double stiffness_n_m = 2.4e4;    ///< contact k [N/m], [1.2e4, 4.8e4]
  double restitution = 0.5;        ///< contact e [1], [0.3, 0.7]
  double friction = 0.15;          ///< contact mu [1], [0.05, 0.3]
  std::array<double, 3> inertia_scale{1.0, 1.0,
                                      1.0};  ///< factor on Jxx, Jyy, Jzz [1], [0.85, 1.15]
  double tau_up_scale = 1.0;       ///< factor on the motor's up time constant [1], [0.7, 1.3]
  double tau_down_scale = 1.0;     ///< factor on the down time constant [1], [0.7, 1.3]
  double imu_odr_error_ppm = 0.0;  ///< IMU clock error [ppm], [-1000, 1000]
  std::uint64_t imu_seed = 1;      ///< IMU noise seed
  // Free-air runs only (zero for the collision runs and the gentle free-air ones).
  double roll_deg = 0.0;                            ///< initial roll [deg], [-60, 60]
  double pitch_deg = 0.0;                           ///< initial pitch [deg], [-60, 60]
  std::array<double, 3> rate_deg_s{0.0, 0.0, 0.0};  ///< initial body rates [deg/s], [-720, 720]
  // The vehicle's own errors.
  int weak_motor = 1;                                ///< the motor whose thrust is scaled, 1..4
  double weak_motor_scale = 1.0;                     ///< its thrust / nominal [1], [0.75, 1.0]
  double mass_scale = 1.0;                           ///< plant mass / config mass [1], [0.85, 1.15]
  std::array<double, 3> cg_offset_m{0.0, 0.0, 0.0};  ///< CG from the frame's centre, FRD [m]
  double hit_height_m = 0.04;  ///< bumper rings above the true CG [m], [-0.05, 0.10]
};

/// Which stream a draw belongs to: collision and free-air draws never share a generator.
enum class Stream : std::uint64_t { kCollision = 1, kFreeAir = 2 };

/// The draw of run `index` of `stream` from `base_seed` (the free-air stream adds the aggressive
/// release to its odd indices).
EnvelopeSample drawSample(std::uint64_t base_seed, Stream stream, std::uint64_t index,
                          const EnvelopeRanges& ranges = EnvelopeRanges::imperfectVehicle());

/// The scenario of a collision run: the wall x = 1 m, the ground, the sample's flight and physics.
plant::Scenario collisionScenario(const EnvelopeSample& sample);
/// The same flight and physics in free air: no wall, no ground.
plant::Scenario freeAirScenario(const EnvelopeSample& sample);

/// The daemon's configuration of a run: the defaults, recovery on (the strategy) or off (the
/// PX4-like baseline).
config::Config strategyConfig(bool recovery_enabled);

}  // namespace qrecover::montecarlo
