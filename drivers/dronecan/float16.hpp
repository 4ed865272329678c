#pragma once
// IEEE 754 binary16 conversion for DSDL float16 fields, bit-identical to libcanard's
// canardConvertNativeFloatToFloat16 (and pydronecan's f16_from_f32, a port of it):
//   - rounding to nearest, ties away from zero (on the magnitude); subnormals supported;
//   - NaN (any payload) -> 0x7FFF, negative NaN -> 0xFFFF; ±inf -> 0x7C00 / 0xFC00;
//   - a finite value that rounds beyond 65504 (|x| >= 65520) -> ±inf.
// float16_from_float() adds the DSDL v0 default cast mode "saturated" in front of that,
// as libuavcan's FloatSpec::saturate does: a FINITE value beyond ±65504 becomes ±65504
// (0x7BFF / 0xFBFF); ±inf and NaN pass unchanged. Where the references disagree:
//   |x| >= 65520 finite:  omav 0x7BFF (libuavcan, pydronecan); libcanard's generated code calls
//                         the raw conversion, so ±inf there.
//   ±inf:                 omav ±inf (libcanard, libuavcan); pydronecan's cast() clamps it to
//                         ±65504 first.
// Pure, noexcept, no heap.
#include <cstdint>

namespace omav::drivers::dronecan {

std::uint16_t float16_from_float(float f) noexcept;          // saturated (DSDL default)
std::uint16_t float16_from_float_raw(float f) noexcept;      // libcanard's conversion exactly
float float16_to_float(std::uint16_t h) noexcept;            // exact; NaN payload kept

}  // namespace omav::drivers::dronecan
