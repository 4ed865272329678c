#pragma once
// The NMPC's wrench bounds (eq. 14-15) as the reference planners take them
// (core/reference/wrench_demand.hpp): the planners scale them by their margin themselves.
#include "core/nmpc/nmpc_params.hpp"
#include "core/reference/wrench_demand.hpp"

namespace omav::nmpc {

inline WrenchBounds reference_bounds(const NmpcParams& p) noexcept {
  WrenchBounds b;
  b.f_min_B_N = p.f_min_B_N;
  b.f_max_B_N = p.f_max_B_N;
  b.tau_max_B_Nm = p.tau_max_B_Nm;
  b.fdot_max_B_N_s = p.fdot_max_B_N_s;
  b.taudot_max_B_Nm_s = p.taudot_max_B_Nm_s;
  return b;
}

}  // namespace omav::nmpc
