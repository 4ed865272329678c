#include "app/omav_fc/operator_link.hpp"

#include <chrono>
#include <cstdio>
#include <thread>

namespace omav::fc {


OperatorLink::OperatorLink(const runtime::RtClock& clock)
    : clock_(clock), requests_(kRingDepth), replies_(kRingDepth) {}

flight::CommandReply OperatorLink::submit(const flight::OperatorCommand& c) {
  if (!accepting_.load(std::memory_order_acquire)) {
    c_.not_running.fetch_add(1, std::memory_order_relaxed);
    throw OperatorUnavailable("the flight threads do not take commands (starting up or shutting down)");
  }
  // Replies left over from a request given up on (never expected: claimed ones are waited for).
  OperatorResult old;
  while (replies_.pop(old)) {
  }
  pending_id_.store(c.id, std::memory_order_release);
  OperatorRequest req;
  req.cmd = c;
  req.enqueued_ns = clock_.now_ns();
  if (!requests_.push(req)) {
    pending_id_.store(0, std::memory_order_release);
    c_.ring_full.fetch_add(1, std::memory_order_relaxed);
    throw OperatorUnavailable("the allocation thread's command queue is full (it does not run); nothing changed");
  }
  c_.submitted.fetch_add(1, std::memory_order_relaxed);

  using Clock = std::chrono::steady_clock;
  auto after = [](double s) {
    return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  };
  auto wait_reply = [&](Clock::time_point until, OperatorResult& out) {
    while (true) {
      while (replies_.pop(out))
        if (out.reply.id == c.id) return true;
      if (Clock::now() >= until) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  };
  OperatorResult res;
  if (wait_reply(after(kReplyWait_s), res)) {
    c_.replied.fetch_add(1, std::memory_order_relaxed);
    return res.reply;
  }
  std::uint32_t expected = c.id;
  if (pending_id_.compare_exchange_strong(expected, 0, std::memory_order_acq_rel)) {
    c_.withdrawn.fetch_add(1, std::memory_order_relaxed);
    throw OperatorUnavailable("the flight step did not take the command within 100 ms; withdrawn, nothing changed");
  }
  // Claimed: its tick answers in the same allocation period.
  if (wait_reply(after(kClaimedReplyWait_s), res)) {
    c_.replied.fetch_add(1, std::memory_order_relaxed);
    return res.reply;
  }
  throw OperatorUnavailable("the flight step took the command but sent no reply within 1.1 s; check status");
}

bool OperatorLink::take(flight::OperatorCommand& out) noexcept {
  OperatorRequest req;
  while (requests_.pop(req)) {
    std::uint32_t expected = req.cmd.id;
    if (expected != 0 && pending_id_.compare_exchange_strong(expected, 0, std::memory_order_acq_rel)) {
      out = req.cmd;
      taken_enqueued_ns_ = req.enqueued_ns;
      return true;
    }
    c_.stale.fetch_add(1, std::memory_order_relaxed);
  }
  return false;
}

void OperatorLink::answer(const flight::CommandReply& r, std::int64_t release_ns, std::int64_t written_ns,
                          bool zero_written) noexcept {
  if (r.verb == flight::OperatorVerb::kKill && r.accepted()) {
    if (zero_written) {
      const std::int64_t d = written_ns - taken_enqueued_ns_;
      kill_to_zero_.record(d);
      last_kill_queued_ns_.store(release_ns - taken_enqueued_ns_, std::memory_order_relaxed);
      last_kill_stage_ns_.store(written_ns - release_ns, std::memory_order_relaxed);
      last_kill_ns_.store(d, std::memory_order_relaxed);
    } else {
      kills_not_zero_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  OperatorResult res;
  res.reply = r;
  res.enqueued_ns = taken_enqueued_ns_;
  res.written_ns = written_ns;
  if (!replies_.push(res)) c_.reply_lost.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace omav::fc
