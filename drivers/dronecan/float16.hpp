#pragma once
// IEEE 754 binary16 conversion for DSDL float16 fields. DSDL casts are "saturated" by default:
// finite values beyond ±65504 become ±65504; infinities and NaN are kept. Rounding is to
// nearest, ties to even; subnormals are supported. Pure, noexcept, no heap.
#include <cstdint>

namespace omav::drivers::dronecan {

std::uint16_t float16_from_float(float f) noexcept;  // saturated
float float16_to_float(std::uint16_t h) noexcept;

}  // namespace omav::drivers::dronecan
