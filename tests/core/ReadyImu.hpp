#pragma once
// An IMU stage that is ready from the first cycle and reports the vehicle level and still: for
// the tests of the stages that do not look at the attitude (ESC link, commands, broadcasts). The
// real IMU path (driver, register model, estimator) has tests of its own.
#include "config/Config.hpp"
#include "daemon/core/ImuSource.hpp"

namespace qrecover::daemon::test {

class ReadyImu final : public ImuSource {
 public:
  ReadyImu() = default;
  /// For LoopHarness, which builds every IMU stage from the bench's configuration.
  explicit ReadyImu(const config::Config& /*config*/) {}
  void update(std::int64_t now_ns, OutputSink& /*sink*/) noexcept override {
    view_.samples_this_cycle = ready_ ? 1 : 0;
    view_.sample_time_ns = ready_ ? now_ns : view_.sample_time_ns;
    view_.samples_total += view_.samples_this_cycle;
    view_.status = ready_ ? ImuStatus::kReady : ImuStatus::kLost;
  }
  [[nodiscard]] const ImuView& view() const noexcept override { return view_; }
  void setFlightContext(double /*expected_thrust_n*/, bool /*untrusted*/) noexcept override {}
  /// false: the IMU stops delivering (as when the driver resets the sensor).
  void setReady(bool ready) noexcept { ready_ = ready; }

 private:
  ImuView view_{};
  bool ready_ = true;
};

}  // namespace qrecover::daemon::test
