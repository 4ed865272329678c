#pragma once
// Receive side of the DroneCAN transfer layer: turns frames into completed transfers.
// One session per subject (data type id, source node) in a fixed table sized at compile
// time. Checks, each with its own counter (nothing is logged, nothing throws):
//  - frame shape: extended 29-bit id, 1..8 bytes (a tail byte), non-final frames of a
//    multi-frame transfer carry 8 bytes, a first frame carries at least the CRC;
//  - toggle: 0 in the first frame, alternating after; a wrong toggle drops the transfer;
//  - transfer id: every frame of a transfer has the start frame's id; a start frame repeating
//    the last completed id within the timeout is a duplicate and dropped; an id that is not
//    last+1 (mod 32) counts a gap (transfers lost in between) but is accepted;
//  - CRC of multi-frame transfers, seeded by the type's signature; length ≤ the type's max;
//  - a transfer idle longer than the timeout is abandoned.
// Session table: kMaxSessions = 128 slots. A full OMAV bus needs 39 subjects: our node's
// esc.RawCommand, actuator.ArrayCommand and NodeStatus (3), 12 ESCs × (esc.Status +
// NodeStatus) (24), 6 servos × (actuator.Status + NodeStatus) (12); 128 leaves room for
// ~90 more (other nodes — GNSS, power, a second controller — several types each). When the
// table is full, the least recently used session idle for longer than the timeout is
// recycled (its transfer, if any, has timed out and its last transfer id no longer counts
// for duplicates: nothing is lost but the gap count of that subject's next transfer); if
// every session was heard within the timeout the frame is dropped and counted (no_session).
// Frames of unknown types, service frames and anonymous frames are counted and ignored.
// Real-time safe: accept() is noexcept, O(sessions), never allocates, never blocks.
// Memory: kMaxSessions × sizeof(Session) (≈ 100 B each: 12.5 kB), fixed.
#include <array>
#include <cstddef>
#include <cstdint>

#include "drivers/dronecan/can_frame.hpp"
#include "drivers/dronecan/data_types.hpp"

namespace omav::drivers::dronecan {

struct RxCounters {
  std::uint64_t frames{0};          // frames offered to accept()
  std::uint64_t transfers{0};       // transfers completed and returned
  std::uint64_t crc_errors{0};
  std::uint64_t toggle_errors{0};
  std::uint64_t malformed{0};       // bad dlc, short non-final frame, too long, bad tid mid-transfer
  std::uint64_t missed_start{0};    // continuation frame with no transfer in progress
  std::uint64_t interrupted{0};     // new start while a transfer was in progress
  std::uint64_t timeouts{0};        // transfer abandoned after the timeout
  std::uint64_t duplicates{0};      // start frame repeating the last transfer id
  std::uint64_t tid_gaps{0};        // transfer id skipped (transfers lost)
  std::uint64_t unknown_type{0};    // message type not subscribed
  std::uint64_t ignored{0};         // service or anonymous frames
  std::uint64_t no_session{0};      // table full of sessions heard within the timeout
};

struct RxTransfer {
  const DataType* type{nullptr};
  std::uint8_t priority{0};
  std::uint8_t source_node{0};
  std::uint8_t transfer_id{0};
  std::int64_t stamp_ns{0};         // receive time of the first frame
  std::size_t length{0};
  const std::uint8_t* payload{nullptr};  // valid until the next accept()
};

class Reassembler {
 public:
  static constexpr std::size_t kMaxSessions = 128;
  static constexpr std::size_t kMaxTypes = 8;

  /// Subscribe to types[0..n) (n ≤ kMaxTypes; extra ignored). timeout_ns: the longest gap
  /// between two frames of one transfer, and how long a transfer id stays "recent".
  Reassembler(const DataType* types, std::size_t n, std::int64_t timeout_ns = 100'000'000) noexcept;
  /// All five known types.
  explicit Reassembler(std::int64_t timeout_ns = 100'000'000) noexcept;

  /// Feed one frame received at now_ns. Returns true and fills out when it completes a transfer.
  bool accept(const CanFrame& f, std::int64_t now_ns, RxTransfer& out) noexcept;

  const RxCounters& counters() const noexcept { return counters_; }
  void reset_counters() noexcept { counters_ = RxCounters{}; }

 private:
  struct Session {
    bool used{false};
    bool in_progress{false};
    bool have_last{false};
    std::uint16_t type_id{0};
    std::uint8_t source_node{0};
    std::uint8_t last_tid{0};       // last completed transfer id
    std::uint8_t tid{0};            // transfer in progress
    bool next_toggle{false};
    std::uint16_t crc{0};
    std::size_t length{0};
    std::int64_t start_ns{0};
    std::int64_t last_frame_ns{0};
    std::int64_t last_done_ns{0};
    std::array<std::uint8_t, kMaxPayloadBytes> buf{};
  };

  Session* find_session(std::uint16_t type_id, std::uint8_t node, std::int64_t now_ns) noexcept;
  bool complete(Session& s, const DataType& t, std::uint8_t priority, RxTransfer& out) noexcept;
  void note_tid(Session& s, std::uint8_t tid) noexcept;

  std::array<const DataType*, kMaxTypes> types_{};
  std::size_t n_types_{0};
  std::int64_t timeout_ns_;
  std::array<Session, kMaxSessions> sessions_{};
  RxCounters counters_{};
  std::array<std::uint8_t, kMaxPayloadBytes> single_{};  // single-frame payload copy
};

}  // namespace omav::drivers::dronecan
