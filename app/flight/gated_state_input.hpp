#pragma once
// A state input that delivers only the samples whose pose the disturbance observer accepted
// (its chi-square gate and NaN checks, paper eq. 19 measurements; a twist rejected alone is
// the filter's model mismatch, see DisturbanceObserver::pose_accepted). A rejected sample is withheld:
// the controller keeps the last accepted one until it goes stale (ControlTask's age check),
// so an outlier never becomes the NMPC's x0. noexcept, allocation-free.
#include "core/control/disturbance_observer.hpp"
#include "hal/state_input.hpp"

namespace omav::flight {

class GatedStateInput final : public hal::StateInput {
 public:
  /// Fuse the sample into the observer (if any) and publish it if accepted.
  /// Returns false if the observer rejected it.
  bool offer(const hal::StateMeasurement& m, DisturbanceObserver* observer) noexcept {
    if (observer != nullptr) {
      observer->update(m.x);
      if (!observer->pose_accepted()) {  // a pose outlier (or NaN): a bad sample
        ++rejected_;
        return false;
      }
    }
    latest_ = m;
    has_ = true;
    return true;
  }
  bool read_latest(hal::StateMeasurement& out) noexcept override {
    if (!has_) return false;
    out = latest_;
    return true;
  }
  std::uint64_t rejected() const noexcept { return rejected_; }

 private:
  hal::StateMeasurement latest_;
  bool has_{false};
  std::uint64_t rejected_{0};
};

}  // namespace omav::flight
