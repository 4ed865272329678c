#pragma once
// Splitting a message transfer into CAN frames (specification, "Transfer layer").
// A payload of at most 7 bytes is a single frame: payload + tail byte (start=end=1,
// toggle=0), no CRC. A longer payload becomes a multi-frame transfer: the transfer CRC (see
// transfer_crc.hpp) little-endian, then the payload, cut into 7-byte pieces, each followed by
// a tail byte; the first frame has start=1, the last end=1, the toggle starts at 0 and
// alternates; every frame but the last carries 8 bytes. All frames share the same id and the
// same 5-bit transfer id, which the publisher increments per transfer (per subject).
// Pure, noexcept, no heap.
#include <cstddef>
#include <cstdint>

#include "drivers/dronecan/can_frame.hpp"
#include "drivers/dronecan/data_types.hpp"

namespace omav::drivers::dronecan {

/// Frames needed for a payload of n bytes.
constexpr std::size_t frames_for_payload(std::size_t n) noexcept {
  return n <= 7 ? 1 : (n + 2 + 6) / 7;
}
inline constexpr std::size_t kMaxFramesPerTransfer = frames_for_payload(kMaxPayloadBytes);

struct TransferHeader {
  const DataType* type{nullptr};
  std::uint8_t priority{16};
  std::uint8_t source_node{1};
  std::uint8_t transfer_id{0};
};

/// Writes the frames into out[0..max_frames); returns how many (0: invalid header, node id,
/// payload too long for the type, or not enough room). stamp_ns is copied into each frame.
std::size_t make_frames(const TransferHeader& h, const std::uint8_t* payload, std::size_t n,
                        std::int64_t stamp_ns, CanFrame* out, std::size_t max_frames) noexcept;

/// Per-subject transfer id counter, 5 bits, wraps 31 -> 0.
class TransferIdCounter {
 public:
  std::uint8_t next() noexcept {
    const std::uint8_t t = tid_;
    tid_ = static_cast<std::uint8_t>((tid_ + 1) & 31u);
    return t;
  }
  std::uint8_t peek() const noexcept { return tid_; }

 private:
  std::uint8_t tid_{0};
};

}  // namespace omav::drivers::dronecan
