#pragma once
// Hold: a constant pose, every derivative zero (the base of a go-to, and the hover of the
// `hold` mode once a go-to or blend has brought the reference to rest). noexcept, no heap.
#include "core/reference/reference.hpp"

namespace omav {

class HoldReference final : public Reference {
 public:
  HoldReference() = default;
  HoldReference(const Vec3& p_W_m, const Quat& q_WB) noexcept { set(p_W_m, q_WB); }
  void set(const Vec3& p_W_m, const Quat& q_WB) noexcept {
    point_ = ReferencePoint{};
    point_.p_W_m = p_W_m;
    point_.q_WB = q_WB.normalized();
  }
  ReferencePoint evaluate(double /*t_s*/) const noexcept override { return point_; }
  const char* name() const noexcept override { return "hold"; }

 private:
  ReferencePoint point_;
};

}  // namespace omav
