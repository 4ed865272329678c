#pragma once
// Which state sample is "newest" by sequence number, such that neither a bogus jump nor a
// sender restart can latch the input (issue 15). With L = the last accepted seq, W = window,
// K = confirm samples, d = seq − L (mod 2^32):
//   1. nothing accepted yet, or L's sample has expired (older than the stamp max age:
//      a gap)                                   -> accept;
//   2. 1 <= d <= W (forward, within the window) -> accept, drop any candidate;
//   3. otherwise (a duplicate, older, or a jump > W) the sample is held as a candidate, not
//      used: if it continues the candidate (1 <= seq − candidate <= W) the chain grows, else
//      it starts a new chain of 1. A chain of K samples is accepted (a restart or a
//      confirmed jump; counted as a resync).
// Hence, with K = 3 (default):
//   - a bogus jump that is not followed costs no genuine sample: the next genuine sample
//     (d = 1) is used;
//   - a bogus sample that did get accepted (the first one ever, or after a gap) and a sender
//     restart (seq back to 1) are overcome by the K-th genuine sample (K − 1 = 2 held), or
//     by the first one once the old sample is older than the max age.
// Pure, noexcept, no heap.
#include <cstdint>

namespace omav::drivers::udp_state {

struct SeqParams {
  std::uint32_t window{200};  // largest forward step accepted at once (1 s at 200 Hz)
  int confirm{3};             // K: consecutive samples that confirm a restart / jump (>= 2)
};

class SeqTracker {
 public:
  enum class Verdict { kAccept, kResync, kHold };
  explicit SeqTracker(SeqParams p = {}) noexcept : p_(p) {}
  /// latest_expired: the last accepted sample is older than the max age (rule 1).
  Verdict offer(std::uint32_t seq, bool latest_expired) noexcept;
  bool have() const noexcept { return have_; }
  std::uint32_t latest() const noexcept { return latest_; }

 private:
  bool forward(std::uint32_t from, std::uint32_t to) const noexcept {
    const std::uint32_t d = to - from;
    return d >= 1 && d <= p_.window;
  }
  SeqParams p_;
  bool have_{false};
  std::uint32_t latest_{0};
  int chain_{0};  // candidate chain length, 0: none
  std::uint32_t cand_{0};
};

}  // namespace omav::drivers::udp_state
