#include "drivers/can_hal/can_receiver.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

namespace omav::drivers::can_hal {

namespace dc = omav::drivers::dronecan;

CanReceiver::CanReceiver(socketcan::SocketCan& can, ActuatorTelemetry& telemetry) noexcept
    : can_(can), telemetry_(telemetry) {}

CanReceiver::~CanReceiver() { stop(); }

void CanReceiver::start(int fifo_priority, bool* fifo_ok) {
  stop();
  run_.store(true);
  th_ = std::thread([this] { loop(); });
  bool ok = false;
  if (fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = fifo_priority;
    ok = pthread_setschedparam(th_.native_handle(), SCHED_FIFO, &sp) == 0;
  }
  if (fifo_ok != nullptr) *fifo_ok = ok;
}

void CanReceiver::stop() {
  run_.store(false);
  if (th_.joinable()) th_.join();
}

CanReceiver::Snapshot CanReceiver::snapshot() const noexcept {
  constexpr auto r = std::memory_order_relaxed;
  return Snapshot{frames_.load(r),  transfers_.load(r), crc_.load(r),  toggle_.load(r),
                  malformed_.load(r), missed_.load(r),  gaps_.load(r), telemetry_.malformed(),
                  timeouts_.load(r), interrupted_.load(r), duplicates_.load(r), no_session_.load(r)};
}

void CanReceiver::loop() noexcept {
  std::int64_t next_service = 0;
  while (run_.load(std::memory_order_relaxed)) {
    std::int64_t now = -1;
    if (can_.wait_readable(10)) {
      // Batched: one recvmmsg per batch and one clock read per batch (each is a host round
      // trip under User-Mode Linux). Transfer timeouts run on the monotonic clock read now
      // (robust to any error in the kernel-stamp conversion); telemetry freshness uses the
      // same clock as health().
      dc::CanFrame frames[socketcan::SocketCan::kMaxBatch];
      std::size_t n;
      while ((n = can_.try_receive_batch(frames, socketcan::SocketCan::kMaxBatch)) > 0) {
        timespec tn{};
        clock_gettime(CLOCK_MONOTONIC, &tn);
        now = static_cast<std::int64_t>(tn.tv_sec) * 1'000'000'000 + tn.tv_nsec;
        for (std::size_t i = 0; i < n; ++i) {
          dc::RxTransfer t;
          if (rx_.accept(frames[i], now, t)) {
            transfers_.fetch_add(1, std::memory_order_relaxed);
            (void)telemetry_.on_transfer(t, now);
          }
        }
        const dc::RxCounters& c = rx_.counters();
        constexpr auto r = std::memory_order_relaxed;
        frames_.store(c.frames, r);
        crc_.store(c.crc_errors, r);
        toggle_.store(c.toggle_errors, r);
        malformed_.store(c.malformed, r);
        missed_.store(c.missed_start, r);
        gaps_.store(c.tid_gaps, r);
        timeouts_.store(c.timeouts, r);
        interrupted_.store(c.interrupted, r);
        duplicates_.store(c.duplicates, r);
        no_session_.store(c.no_session, r);
        if (n < socketcan::SocketCan::kMaxBatch) break;  // drained: back to poll
      }
    }
    if (now < 0) {
      timespec ts{};
      clock_gettime(CLOCK_MONOTONIC, &ts);
      now = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
    }
    if (now >= next_service) {  // link check at 10 Hz
      can_.service();
      next_service = now + 100'000'000;
    }
  }
}

}  // namespace omav::drivers::can_hal
