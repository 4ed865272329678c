#pragma once
// DSDL (UAVCAN v0) bit-level serialization over a caller-owned byte buffer.
// Rules (specification, "Data structure serialization"): fields are concatenated with no
// padding; within a byte the most significant bit comes first; a scalar of N bits is laid out
// as its little-endian bytes, where the last, partial byte holds the value's top N mod 8 bits.
// Example: int14 v = 0x1ABC occupies 14 stream bits: the 8 bits of 0xBC, then the 6 low bits
// of 0x1A (= the value's bits 13..8). Pure, noexcept, no heap. Overruns set a sticky flag.
#include <cstddef>
#include <cstdint>

namespace omav::drivers::dronecan {

class BitWriter {
 public:
  /// buf must hold capacity_bytes; it is zeroed first.
  BitWriter(std::uint8_t* buf, std::size_t capacity_bytes) noexcept;
  void put_unsigned(std::uint64_t value, unsigned bits) noexcept;  // bits 1..64
  void put_signed(std::int64_t value, unsigned bits) noexcept;     // two's complement
  void skip(unsigned bits) noexcept;                               // void fields (zeros)
  std::size_t bit_length() const noexcept { return pos_bits_; }
  std::size_t byte_length() const noexcept { return (pos_bits_ + 7) / 8; }
  bool overflow() const noexcept { return overflow_; }

 private:
  void put_bit(bool b) noexcept;
  std::uint8_t* buf_;
  std::size_t cap_bits_;
  std::size_t pos_bits_{0};
  bool overflow_{false};
};

class BitReader {
 public:
  BitReader(const std::uint8_t* buf, std::size_t len_bytes) noexcept
      : buf_(buf), len_bits_(len_bytes * 8) {}
  std::uint64_t get_unsigned(unsigned bits) noexcept;  // 0 bits past the end, flag set
  std::int64_t get_signed(unsigned bits) noexcept;     // sign-extended
  void skip(unsigned bits) noexcept;
  std::size_t remaining_bits() const noexcept {
    return pos_bits_ >= len_bits_ ? 0 : len_bits_ - pos_bits_;
  }
  bool underflow() const noexcept { return underflow_; }

 private:
  bool get_bit() noexcept;
  const std::uint8_t* buf_;
  std::size_t len_bits_;
  std::size_t pos_bits_{0};
  bool underflow_{false};
};

}  // namespace omav::drivers::dronecan
