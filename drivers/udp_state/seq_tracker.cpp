#include "drivers/udp_state/seq_tracker.hpp"

namespace omav::drivers::udp_state {

SeqTracker::Verdict SeqTracker::offer(std::uint32_t seq, bool latest_expired) noexcept {
  if (!have_ || latest_expired || forward(latest_, seq)) {
    const bool resync = have_ && !forward(latest_, seq);
    have_ = true;
    latest_ = seq;
    chain_ = 0;
    return resync ? Verdict::kResync : Verdict::kAccept;
  }
  chain_ = (chain_ > 0 && forward(cand_, seq)) ? chain_ + 1 : 1;
  cand_ = seq;
  if (chain_ < p_.confirm) return Verdict::kHold;
  latest_ = seq;
  chain_ = 0;
  return Verdict::kResync;
}

}  // namespace omav::drivers::udp_state
