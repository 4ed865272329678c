#pragma once
// Transfer CRC of DroneCAN multi-frame transfers: CRC-16-CCITT-FALSE (poly 0x1021, init
// 0xFFFF, no reflection, no final xor; check value of "123456789" is 0x29B1), computed over the
// 8-byte data type signature in little-endian order followed by the payload (specification
// section 4.1, "Transfer CRC"). Single-frame transfers carry no CRC.
// Pure, noexcept, no heap; bitwise (no table) since payloads are at most a few dozen bytes.
#include <cstddef>
#include <cstdint>

namespace omav::drivers::dronecan {

class TransferCrc {
 public:
  constexpr TransferCrc() noexcept = default;
  constexpr void add(std::uint8_t byte) noexcept {
    value_ = static_cast<std::uint16_t>(value_ ^ static_cast<std::uint16_t>(byte << 8));
    for (int i = 0; i < 8; ++i) {
      const bool msb = (value_ & 0x8000u) != 0;
      value_ = static_cast<std::uint16_t>(value_ << 1);
      if (msb) value_ = static_cast<std::uint16_t>(value_ ^ 0x1021u);
    }
  }
  constexpr void add(const std::uint8_t* bytes, std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) add(bytes[i]);
  }
  /// Feed the data type signature, least significant byte first.
  constexpr void add_signature(std::uint64_t signature) noexcept {
    for (int i = 0; i < 8; ++i) add(static_cast<std::uint8_t>(signature >> (8 * i)));
  }
  constexpr std::uint16_t get() const noexcept { return value_; }

 private:
  std::uint16_t value_{0xFFFFu};
};

/// CRC of a transfer: signature, then payload.
constexpr std::uint16_t transfer_crc(std::uint64_t signature, const std::uint8_t* payload,
                                     std::size_t n) noexcept {
  TransferCrc c;
  c.add_signature(signature);
  c.add(payload, n);
  return c.get();
}

}  // namespace omav::drivers::dronecan
