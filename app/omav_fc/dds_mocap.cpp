#include "app/omav_fc/dds_mocap.hpp"

#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>

#include "app/omav_fc/dds_node.hpp"
#include "app/runtime/cpu_affinity.hpp"
#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"

namespace omav::fc {

namespace {
std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

struct DdsMocap::Impl {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Writer> writer;
  std::array<char, 32> frame{}, child{};
  explicit Impl(const config::DdsConfig& c) {
    dds::DdsParams p;
    p.domain_id = c.domain_id;
    p.ns = c.ns;
    participant = std::make_unique<dds::Participant>(p);
    writer = std::make_unique<dds::Writer>(*participant, dds::kOdometryTopic);
    std::snprintf(frame.data(), frame.size(), "%s", c.world_frame_id.c_str());
    std::snprintf(child.data(), child.size(), "%s", c.body_frame_id.c_str());
  }
};

DdsMocap::DdsMocap(const config::DdsConfig& cfg, hal::StateInput& world_samples, std::int64_t sample_period_ns,
                   double vanish_at_s)
    : impl_(std::make_unique<Impl>(cfg)), samples_(world_samples), fifo_priority_(cfg.fifo_priority), cpu_(cfg.cpu), period_ns_(sample_period_ns), vanish_at_s_(vanish_at_s) {}

DdsMocap::~DdsMocap() { stop(); }

void DdsMocap::start(const hal::TimeBase& tb, const std::atomic<std::int64_t>& takeoff_ns) {
  stop_.store(false);
  thread_ = std::thread([this, tb, &takeoff_ns] { loop(tb, takeoff_ns); });
}

void DdsMocap::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void DdsMocap::loop(const hal::TimeBase tb, const std::atomic<std::int64_t>& takeoff_ns) {
  hal::StateMeasurement m;
  std::uint32_t last_seq = 0;
  bool any = false;
  nav_msgs_msg_dds__Odometry_ msg{};
  if (const std::string w = runtime::pin_this_thread_or_warn("dds mocap", cpu_); !w.empty()) {
    pin_refused_.store(true, std::memory_order_relaxed);
    std::fprintf(stderr, "omav_fc: dds: %s\n", w.c_str());
  }
  if (!set_dds_thread_fifo(fifo_priority_))
    std::fprintf(stderr, "omav_fc: dds: SCHED_FIFO %d refused for the mocap thread (running SCHED_OTHER)\n",
                 fifo_priority_);
  while (!stop_.load(std::memory_order_acquire)) {
    if (impl_->writer && vanish_at_s_ >= 0.0) {
      const std::int64_t to = takeoff_ns.load(std::memory_order_acquire);
      if (to >= 0 && hal::flight_time_s(tb.runtime_from_monotonic(mono_ns()), to) >= vanish_at_s_) {
        impl_->writer.reset();       // the publisher vanishes: its readers' matched count drops
        impl_->participant.reset();
        vanished_.store(true, std::memory_order_relaxed);
      }
    }
    // Wait for the next sample instant of the world (runtime time k · period), then look every
    // 20 µs until the sample is there (the sim thread steps the world at 1 kHz), at most 1 ms.
    const std::int64_t now_rt = tb.runtime_from_monotonic(mono_ns());
    const std::int64_t next_rt = (now_rt / period_ns_ + 1) * period_ns_;
    std::this_thread::sleep_for(std::chrono::nanoseconds(next_rt - now_rt));
    for (int tries = 0; tries < 50 && !stop_.load(std::memory_order_relaxed); ++tries) {
      if (impl_->writer && samples_.read_latest(m) && (!any || m.seq != last_seq)) {
        any = true;
        last_seq = m.seq;
        // The world stamps its samples on runtime time; a mocap stamps on its clock.
        dds::odometry_from_state(m.x, tb.monotonic_from_runtime(m.stamp_ns), impl_->frame.data(), impl_->child.data(),
                                 msg);
        if (impl_->writer->write(&msg)) published_.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  }
}

}  // namespace omav::fc
