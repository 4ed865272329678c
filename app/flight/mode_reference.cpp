#include "app/flight/mode_reference.hpp"

#include <limits>

namespace omav::flight {

const char* to_string(ReferenceKind k) noexcept {
  switch (k) {
    case ReferenceKind::kHold: return "hold";
    case ReferenceKind::kScenario: return "scenario";
    case ReferenceKind::kTakeoff: return "takeoff";
    case ReferenceKind::kGoto: return "goto";
    case ReferenceKind::kLand: return "land";
    case ReferenceKind::kTrack: return "track";
  }
  return "unknown";
}

ReferencePoint ModeReference::evaluate(double t_s) const noexcept {
  switch (kind_) {
    case ReferenceKind::kHold: return hold_.evaluate(t_s);
    case ReferenceKind::kScenario: return scenario_ != nullptr ? scenario_->evaluate(t_s) : hold_.evaluate(t_s);
    case ReferenceKind::kTakeoff: return takeoff_.evaluate(t_s);
    case ReferenceKind::kGoto: return goto_.evaluate(t_s);
    case ReferenceKind::kLand: return land_.evaluate(t_s);
    case ReferenceKind::kTrack: {
      if (traj_ == nullptr) return hold_.evaluate(t_s);
      if (t_s >= goto_.start_s()) return goto_.evaluate(t_s);  // the stop after the end
      const ShiftedReference base(*traj_, t_shift_s_);
      return blend_.evaluate(base, t_s);
    }
  }
  return hold_.evaluate(t_s);
}

double ModeReference::settled_s() const noexcept {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  switch (kind_) {
    case ReferenceKind::kHold: return -kInf;
    case ReferenceKind::kTakeoff: return takeoff_.end_s();
    case ReferenceKind::kGoto:
    case ReferenceKind::kTrack: return goto_.end_s();
    case ReferenceKind::kScenario:
    case ReferenceKind::kLand: return kInf;
  }
  return kInf;
}

void ModeReference::set_hold(const Vec3& p_W_m, const Quat& q_WB) noexcept {
  hold_.set(p_W_m, q_WB);
  kind_ = ReferenceKind::kHold;
  ++gen_;
}
void ModeReference::set_scenario(const Reference& scenario) noexcept {
  scenario_ = &scenario;
  kind_ = ReferenceKind::kScenario;
  ++gen_;
}
void ModeReference::set_takeoff(const TakeoffReference& r) noexcept {
  takeoff_ = r;
  kind_ = ReferenceKind::kTakeoff;
  ++gen_;
}
void ModeReference::set_goto(const GotoReference& r) noexcept {
  goto_ = r;
  kind_ = ReferenceKind::kGoto;
  ++gen_;
}
void ModeReference::set_land(const LandReference& r) noexcept {
  land_ = r;
  kind_ = ReferenceKind::kLand;
  ++gen_;
}
void ModeReference::set_track(const SampledTrajectory& traj, std::int32_t slot, double t_shift_s,
                              const ReferenceBlend& blend, const GotoReference& stop) noexcept {
  traj_ = &traj;
  slot_ = slot;
  t_shift_s_ = t_shift_s;
  blend_ = blend;
  goto_ = stop;
  kind_ = ReferenceKind::kTrack;
  ++gen_;
}

}  // namespace omav::flight
