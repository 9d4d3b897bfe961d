#pragma once
// The daemon's real IMU stage (ImuPipeline: driver, mounting, gyro bias at rest, estimator) over
// the ICM-42688-P register model, which this fixture feeds with a vehicle at rest: level, gravity
// and a little deterministic noise (a live sensor's LSBs always move), at the configured ODR. For
// the loop core's tests of arming on the IMU, the IMU failsafe and the fault events.
#include <array>
#include <cstdint>

#include "config/Config.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"

namespace qrecover::daemon::test {

class ModelImu final : public ImuSource {
 public:
  explicit ModelImu(const config::Config& config)
      : period_ns_(1'000'000'000 / config.imu.odr_hz),
        pipeline_(model_, imuPipelineConfigFrom(config)) {}

  void update(std::int64_t now_ns, OutputSink& sink) noexcept override {
    if (next_sample_ns_ == 0) {
      next_sample_ns_ = now_ns;
    }
    // The sensor samples on its own clock; the loop reads whatever is in the FIFO.
    while (next_sample_ns_ <= now_ns) {
      model_.setTime(next_sample_ns_);
      if (model_.sampleRateHz() > 0) {
        const double wobble = 1e-3 * static_cast<double>(static_cast<int>(k_ % 7) - 3);
        model_.pushSample({wobble, -wobble, -9.80665 + wobble}, {wobble, 2.0 * wobble, -wobble},
                          30.0);
        ++k_;
      }
      next_sample_ns_ += period_ns_;
    }
    model_.setTime(now_ns);
    pipeline_.update(now_ns, sink);
  }
  [[nodiscard]] const ImuView& view() const noexcept override { return pipeline_.view(); }
  void setFlightContext(double expected_thrust_n, bool untrusted) noexcept override {
    pipeline_.setFlightContext(expected_thrust_n, untrusted);
  }

  emu::Icm42688Model& model() noexcept { return model_; }
  const ImuPipeline& pipeline() const noexcept { return pipeline_; }
  ImuPipeline& pipeline() noexcept { return pipeline_; }

 private:
  std::int64_t period_ns_;
  std::int64_t next_sample_ns_ = 0;
  std::uint64_t k_ = 0;
  emu::Icm42688Model model_;
  ImuPipeline pipeline_;
};

}  // namespace qrecover::daemon::test
