#pragma once
// omav_fc's path for operator commands (issue 12 item 4; docs/operator-protocol.md) between the
// operator server's thread (SCHED_OTHER, may allocate) and the allocation thread (real time):
// two fixed single-producer/single-consumer rings (app/telemetry/spsc_ring.hpp), allocated by
// the constructor, and one atomic word that decides who owns a request.
//
//   operator thread  submit(c):   pending := c.id; push {c, enqueue time} → requests
//                                 wait for the reply with c.id on `replies`
//   allocation thread take():     pop; claim it (CAS pending c.id → 0); stale ones dropped
//                                 ... FlightStep::allocate(in.op = &c) ...
//                    answer(r):   push {reply, enqueue time, HAL-write time} → replies
//
// Timeout policy: if the allocation thread has not claimed the request within the wait
// (kReplyWait_s), submit() withdraws it (CAS pending c.id → 0): whichever CAS wins decides,
// so a withdrawn command is never executed and the operator hears `unavailable` ("did not
// take the command ... nothing changed"). A claimed command is always answered (the tick that
// claimed it replies in the same period); submit() then waits for that reply. A full request
// ring (only possible with a stalled allocation thread) is refused the same way.
// Ownership: the operator thread is the only producer of `requests` and the only consumer of
// `replies`; the allocation thread the reverse. take()/answer() are noexcept, wait-free, never
// allocate, lock or format.
#include <atomic>
#include <cstdint>

#include "app/flight/operator_command.hpp"
#include "app/ops/operator_server.hpp"
#include "app/runtime/histogram.hpp"
#include "app/runtime/rt_clock.hpp"
#include "app/telemetry/spsc_ring.hpp"

namespace omav::fc {

/// What submit() throws when the command did not reach the flight step: the operator server
/// answers "refused: unavailable: WHAT" (docs/operator-protocol.md).
using OperatorUnavailable = ops::HandlerUnavailable;

struct OperatorRequest {
  flight::OperatorCommand cmd;
  std::int64_t enqueued_ns{0};    // link clock when pushed
};

struct OperatorResult {
  flight::CommandReply reply;
  std::int64_t enqueued_ns{0};
  std::int64_t written_ns{0};     // link clock after the allocation tick (and its HAL write)
};

struct OperatorLinkCounters {
  std::atomic<std::uint64_t> submitted{0};   // pushed into the request ring
  std::atomic<std::uint64_t> replied{0};     // replies received by submit()
  std::atomic<std::uint64_t> withdrawn{0};   // not claimed in time: withdrawn, `unavailable`
  std::atomic<std::uint64_t> ring_full{0};   // request ring full: `unavailable`
  std::atomic<std::uint64_t> not_running{0}; // refused before the flight threads take commands
  std::atomic<std::uint64_t> stale{0};       // popped by the allocation thread after withdrawal
  std::atomic<std::uint64_t> reply_lost{0};  // reply ring full (never expected)
};

class OperatorLink {
 public:
  static constexpr std::size_t kRingDepth = 8;
  /// How long submit() waits for the allocation thread to claim a request (20 allocation
  /// periods at 200 Hz), and then for the claimed request's reply.
  static constexpr double kReplyWait_s = 0.1;
  static constexpr double kClaimedReplyWait_s = 1.0;

  /// Start-up: allocates both rings. `clock` stamps enqueue and HAL-write times.
  explicit OperatorLink(const runtime::RtClock& clock);
  OperatorLink(const OperatorLink&) = delete;
  OperatorLink& operator=(const OperatorLink&) = delete;

  // ---- operator thread ---------------------------------------------------------------------
  /// Pass c (id != 0) to the allocation thread and wait for its reply (bounded: at most
  /// kReplyWait_s + kClaimedReplyWait_s). Throws OperatorUnavailable if it did not reach the
  /// flight step (not accepting, ring full, not claimed in time). Not real-time: sleeps.
  flight::CommandReply submit(const flight::OperatorCommand& c);
  /// Main thread: the flight threads take commands from now on (after the heap/lock monitor
  /// is armed) / no longer (shutdown). Before and after, submit() answers `unavailable`.
  void set_accepting(bool on) noexcept { accepting_.store(on, std::memory_order_release); }

  // ---- allocation thread -------------------------------------------------------------------
  /// The next request this thread now owns (stale, withdrawn ones are dropped). Wait-free.
  bool take(flight::OperatorCommand& out) noexcept;
  /// The reply to the request take() returned last; release_ns: the scheduled release of the
  /// tick that took it, written_ns: the link clock after that tick's HAL write. Records the
  /// enqueue → HAL-write latency of an accepted kill whose command reached the HAL with every
  /// rotor at zero (zero_written), split into queueing (enqueue → release: at most one
  /// allocation period unless the loop skipped releases) and the stage's own delay (release →
  /// write: wake-up latency + compute). Wait-free.
  void answer(const flight::CommandReply& r, std::int64_t release_ns, std::int64_t written_ns,
              bool zero_written) noexcept;

  // ---- any thread --------------------------------------------------------------------------
  const OperatorLinkCounters& counters() const noexcept { return c_; }
  /// kill: enqueue → HAL write of the all-zero command (allocation thread writes).
  const runtime::LatencyHistogram& kill_to_zero() const noexcept { return kill_to_zero_; }
  std::int64_t last_kill_to_zero_ns() const noexcept { return last_kill_ns_.load(std::memory_order_relaxed); }
  /// ... of which enqueue → release of the tick that took it (negative: the tick was released
  /// before the enqueue and woke after it) and release → HAL write.
  std::int64_t last_kill_queued_ns() const noexcept { return last_kill_queued_ns_.load(std::memory_order_relaxed); }
  std::int64_t last_kill_stage_ns() const noexcept { return last_kill_stage_ns_.load(std::memory_order_relaxed); }
  /// Accepted kills whose tick did not write all-zero rotor commands (must stay 0).
  std::uint64_t kills_not_zero() const noexcept { return kills_not_zero_.load(std::memory_order_relaxed); }
  const runtime::RtClock& clock() const noexcept { return clock_; }

 private:
  const runtime::RtClock& clock_;
  telemetry::SpscRing<OperatorRequest> requests_;
  telemetry::SpscRing<OperatorResult> replies_;
  std::atomic<std::uint32_t> pending_id_{0};  // the request submit() waits for (0: none)
  std::atomic<bool> accepting_{false};
  std::int64_t taken_enqueued_ns_{0};         // allocation thread: the request take() returned
  OperatorLinkCounters c_;
  runtime::LatencyHistogram kill_to_zero_;
  std::atomic<std::int64_t> last_kill_ns_{-1};
  std::atomic<std::int64_t> last_kill_queued_ns_{0};
  std::atomic<std::int64_t> last_kill_stage_ns_{0};
  std::atomic<std::uint64_t> kills_not_zero_{0};
};

}  // namespace omav::fc
