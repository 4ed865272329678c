#include "drivers/dronecan/reassembler.hpp"

#include "drivers/dronecan/can_id.hpp"
#include "drivers/dronecan/transfer_crc.hpp"

namespace omav::drivers::dronecan {

Reassembler::Reassembler(const DataType* types, std::size_t n, std::int64_t timeout_ns) noexcept
    : timeout_ns_(timeout_ns) {
  for (std::size_t i = 0; i < n && i < kMaxTypes; ++i) types_[n_types_++] = &types[i];
}

Reassembler::Reassembler(std::int64_t timeout_ns) noexcept
    : Reassembler(kAllDataTypes, sizeof kAllDataTypes / sizeof kAllDataTypes[0], timeout_ns) {}

Reassembler::Session* Reassembler::find_session(std::uint16_t type_id, std::uint8_t node,
                                                std::int64_t now_ns) noexcept {
  Session* free_slot = nullptr;
  Session* lru = nullptr;  // least recently heard session idle for longer than the timeout
  for (Session& s : sessions_) {
    if (s.used && s.type_id == type_id && s.source_node == node) return &s;
    if (!s.used) {
      if (free_slot == nullptr) free_slot = &s;
    } else if (now_ns - s.last_frame_ns > timeout_ns_ && (lru == nullptr || s.last_frame_ns < lru->last_frame_ns)) {
      lru = &s;
    }
  }
  Session* s = free_slot != nullptr ? free_slot : lru;
  if (s == nullptr) return nullptr;
  *s = Session{};
  s->used = true;
  s->type_id = type_id;
  s->source_node = node;
  return s;
}

void Reassembler::note_tid(Session& s, std::uint8_t tid) noexcept {
  if (s.have_last && tid != ((s.last_tid + 1u) & kTransferIdMask)) ++counters_.tid_gaps;
}

bool Reassembler::complete(Session& s, const DataType& t, std::uint8_t priority,
                           RxTransfer& out) noexcept {
  s.in_progress = false;
  if (transfer_crc(t.signature, s.buf.data(), s.length) != s.crc) {
    ++counters_.crc_errors;
    return false;
  }
  note_tid(s, s.tid);
  s.have_last = true;
  s.last_tid = s.tid;
  s.last_done_ns = s.last_frame_ns;
  out = RxTransfer{&t, priority, s.source_node, s.tid, s.start_ns, s.length, s.buf.data()};
  ++counters_.transfers;
  return true;
}

bool Reassembler::accept(const CanFrame& f, std::int64_t now_ns, RxTransfer& out) noexcept {
  ++counters_.frames;
  if (f.dlc < 1 || f.dlc > 8 || (f.id & ~kExtendedIdMask) != 0) {
    ++counters_.malformed;
    return false;
  }
  const FrameId id = parse_id(f.id);
  if (id.service || id.source_node == 0) {
    ++counters_.ignored;
    return false;
  }
  const DataType* type = nullptr;
  for (std::size_t i = 0; i < n_types_; ++i)
    if (types_[i]->id == id.data_type_id) type = types_[i];
  if (type == nullptr) {
    ++counters_.unknown_type;
    return false;
  }
  const TailByte tail = parse_tail(f.data[f.dlc - 1u]);
  const std::size_t len = f.dlc - 1u;
  Session* s = find_session(id.data_type_id, id.source_node, now_ns);
  if (s == nullptr) {
    ++counters_.no_session;
    return false;
  }
  if (s->in_progress && now_ns - s->last_frame_ns > timeout_ns_) {
    ++counters_.timeouts;
    s->in_progress = false;
  }

  if (tail.start) {
    if (tail.toggle) {
      ++counters_.toggle_errors;
      return false;
    }
    if (s->in_progress) {
      ++counters_.interrupted;
      s->in_progress = false;
    }
    if (s->have_last && tail.transfer_id == s->last_tid && now_ns - s->last_done_ns <= timeout_ns_) {
      ++counters_.duplicates;
      return false;
    }
    if (tail.end) {  // single-frame transfer
      if (len > type->max_payload_bytes) {
        ++counters_.malformed;
        return false;
      }
      for (std::size_t i = 0; i < len; ++i) single_[i] = f.data[i];
      note_tid(*s, tail.transfer_id);
      s->have_last = true;
      s->last_tid = tail.transfer_id;
      s->last_frame_ns = now_ns;
      s->last_done_ns = now_ns;
      out = RxTransfer{type, id.priority, id.source_node, tail.transfer_id,
                       f.stamp_ns != 0 ? f.stamp_ns : now_ns, len, single_.data()};
      ++counters_.transfers;
      return true;
    }
    if (f.dlc != 8) {  // a first frame that is not the last is full: CRC + 5 payload bytes
      ++counters_.malformed;
      return false;
    }
    s->in_progress = true;
    s->tid = tail.transfer_id;
    s->next_toggle = true;
    s->crc = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
    s->length = len - 2;
    for (std::size_t i = 0; i < s->length; ++i) s->buf[i] = f.data[2 + i];
    s->start_ns = f.stamp_ns != 0 ? f.stamp_ns : now_ns;
    s->last_frame_ns = now_ns;
    return false;
  }

  // Continuation frame.
  if (!s->in_progress) {
    ++counters_.missed_start;
    return false;
  }
  if (tail.transfer_id != s->tid) {
    ++counters_.malformed;
    s->in_progress = false;
    return false;
  }
  if (tail.toggle != s->next_toggle) {
    ++counters_.toggle_errors;
    s->in_progress = false;
    return false;
  }
  if ((!tail.end && f.dlc != 8) || (tail.end && len == 0) ||
      s->length + len > type->max_payload_bytes) {
    ++counters_.malformed;
    s->in_progress = false;
    return false;
  }
  for (std::size_t i = 0; i < len; ++i) s->buf[s->length + i] = f.data[i];
  s->length += len;
  s->next_toggle = !s->next_toggle;
  s->last_frame_ns = now_ns;
  if (!tail.end) return false;
  return complete(*s, *type, id.priority, out);
}

}  // namespace omav::drivers::dronecan
