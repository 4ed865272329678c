#include "drivers/dronecan/bit_stream.hpp"

namespace omav::drivers::dronecan {

BitWriter::BitWriter(std::uint8_t* buf, std::size_t capacity_bytes) noexcept
    : buf_(buf), cap_bits_(capacity_bytes * 8) {
  for (std::size_t i = 0; i < capacity_bytes; ++i) buf_[i] = 0;
}

void BitWriter::put_bit(bool b) noexcept {
  if (pos_bits_ >= cap_bits_) {
    overflow_ = true;
    return;
  }
  if (b) buf_[pos_bits_ / 8] = static_cast<std::uint8_t>(buf_[pos_bits_ / 8] | (0x80u >> (pos_bits_ % 8)));
  ++pos_bits_;
}

void BitWriter::put_unsigned(std::uint64_t value, unsigned bits) noexcept {
  if (bits == 0 || bits > 64) {
    overflow_ = true;
    return;
  }
  // Whole little-endian bytes first, each most significant bit first ...
  const unsigned whole = bits / 8;
  for (unsigned i = 0; i < whole; ++i) {
    const auto byte = static_cast<std::uint8_t>(value >> (8 * i));
    for (int b = 7; b >= 0; --b) put_bit(((byte >> b) & 1u) != 0);
  }
  // ... then the remaining top bits of the value, most significant first.
  const unsigned rest = bits % 8;
  if (rest != 0) {
    const auto top = static_cast<std::uint8_t>(value >> (8 * whole));
    for (int b = static_cast<int>(rest) - 1; b >= 0; --b) put_bit(((top >> b) & 1u) != 0);
  }
}

void BitWriter::put_signed(std::int64_t value, unsigned bits) noexcept {
  put_unsigned(static_cast<std::uint64_t>(value), bits);
}

void BitWriter::skip(unsigned bits) noexcept {
  for (unsigned i = 0; i < bits; ++i) put_bit(false);
}

bool BitReader::get_bit() noexcept {
  if (pos_bits_ >= len_bits_) {
    underflow_ = true;
    return false;
  }
  const unsigned byte = buf_[pos_bits_ / 8];
  const unsigned shift = 7u - static_cast<unsigned>(pos_bits_ % 8u);
  const bool b = ((byte >> shift) & 1u) != 0;
  ++pos_bits_;
  return b;
}

std::uint64_t BitReader::get_unsigned(unsigned bits) noexcept {
  if (bits == 0 || bits > 64) {
    underflow_ = true;
    return 0;
  }
  std::uint64_t v = 0;
  const unsigned whole = bits / 8;
  for (unsigned i = 0; i < whole; ++i) {
    std::uint64_t byte = 0;
    for (int b = 0; b < 8; ++b) byte = (byte << 1) | (get_bit() ? 1u : 0u);
    v |= byte << (8 * i);
  }
  const unsigned rest = bits % 8;
  if (rest != 0) {
    std::uint64_t top = 0;
    for (unsigned b = 0; b < rest; ++b) top = (top << 1) | (get_bit() ? 1u : 0u);
    v |= top << (8 * whole);
  }
  return v;
}

std::int64_t BitReader::get_signed(unsigned bits) noexcept {
  const std::uint64_t u = get_unsigned(bits);
  if (bits == 0 || bits >= 64) return static_cast<std::int64_t>(u);
  const std::uint64_t sign = std::uint64_t{1} << (bits - 1);
  if ((u & sign) == 0) return static_cast<std::int64_t>(u);
  return static_cast<std::int64_t>(u | ~((sign << 1) - 1));  // sign-extend
}

void BitReader::skip(unsigned bits) noexcept {
  for (unsigned i = 0; i < bits; ++i) (void)get_bit();
}

}  // namespace omav::drivers::dronecan
