// omav_fc's operator command path (app/omav_fc/operator_link.hpp) and `track` trajectory slots
// (app/omav_fc/trajectory_slot_table.hpp), without the binary: a fake allocation thread takes
// and answers. Specification: a command is executed exactly when it was answered by the flight
// step; a command not taken within the wait is withdrawn and never executed later; the
// allocation side never touches the heap; a kill's latency is recorded only when its tick
// wrote all-zero rotor commands. Slots: a free slot is one neither in use nor just commanded;
// a bad file is refused with the trajectory file's own error text.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "app/omav_fc/operator_link.hpp"
#include "app/omav_fc/trajectory_slot_table.hpp"
#include "app/runtime/rt_clock.hpp"
#include "tests/support/alloc_counter.hpp"

namespace omav::fc {
namespace {

namespace fs = std::filesystem;
using flight::CommandRefusal;
using flight::CommandReply;
using flight::OperatorCommand;
using flight::OperatorVerb;

OperatorCommand command(OperatorVerb v, std::uint32_t id) {
  OperatorCommand c;
  c.verb = v;
  c.id = id;
  return c;
}

// The allocation thread's side: poll take() every `period`, answer after `delay`.
class FakeAllocation {
 public:
  FakeAllocation(OperatorLink& link, std::chrono::microseconds period, std::chrono::milliseconds delay = {})
      : link_(link), t_([this, period, delay] {
          while (!stop_.load()) {
            OperatorCommand c;
            if (link_.take(c)) {
              ++taken_;
              last_verb_ = c.verb;
              std::this_thread::sleep_for(delay);
              CommandReply r;
              r.id = c.id;
              r.verb = c.verb;
              std::snprintf(r.detail, sizeof r.detail, "done %u", c.id);
              const std::int64_t now = runtime::monotonic_clock().now_ns();
              link_.answer(r, now, now, true);
            }
            std::this_thread::sleep_for(period);
          }
        }) {}
  ~FakeAllocation() {
    stop_ = true;
    t_.join();
  }
  int taken() const { return taken_.load(); }

 private:
  OperatorLink& link_;
  std::atomic<bool> stop_{false};
  std::atomic<int> taken_{0};
  std::atomic<OperatorVerb> last_verb_{OperatorVerb::kNone};
  std::thread t_;
};

TEST(OperatorLink, RefusesAsUnavailableBeforeTheFlightThreadsTakeCommands) {
  OperatorLink link(runtime::monotonic_clock());
  try {
    link.submit(command(OperatorVerb::kArm, 1));
    FAIL() << "no exception";
  } catch (const OperatorUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("do not take commands"), std::string::npos) << e.what();
  }
  EXPECT_EQ(link.counters().not_running.load(), 1u);
  OperatorCommand c;
  EXPECT_FALSE(link.take(c)) << "nothing was queued";
}

TEST(OperatorLink, ATakenCommandIsAnsweredWithItsOwnReply) {
  OperatorLink link(runtime::monotonic_clock());
  link.set_accepting(true);
  FakeAllocation alloc(link, std::chrono::microseconds(500));
  for (std::uint32_t id = 1; id <= 20; ++id) {
    const CommandReply r = link.submit(command(OperatorVerb::kHold, id));
    EXPECT_EQ(r.id, id);
    EXPECT_EQ(std::string(r.detail), "done " + std::to_string(id));
  }
  EXPECT_EQ(alloc.taken(), 20);
  EXPECT_EQ(link.counters().replied.load(), 20u);
  EXPECT_EQ(link.counters().withdrawn.load(), 0u);
}

TEST(OperatorLink, ACommandNotTakenInTimeIsWithdrawnAndNeverExecuted) {
  OperatorLink link(runtime::monotonic_clock());
  link.set_accepting(true);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(link.submit(command(OperatorVerb::kTakeoff, 7)), OperatorUnavailable);
  const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(waited_s, OperatorLink::kReplyWait_s);
  EXPECT_LT(waited_s, OperatorLink::kReplyWait_s + OperatorLink::kClaimedReplyWait_s);
  EXPECT_EQ(link.counters().withdrawn.load(), 1u);
  // The allocation thread comes back: the withdrawn takeoff is dropped, not flown.
  OperatorCommand c;
  EXPECT_FALSE(link.take(c));
  EXPECT_EQ(link.counters().stale.load(), 1u);
  // The next command goes through as usual.
  FakeAllocation alloc(link, std::chrono::microseconds(500));
  EXPECT_EQ(link.submit(command(OperatorVerb::kLand, 8)).id, 8u);
  EXPECT_EQ(alloc.taken(), 1);
}

TEST(OperatorLink, ACommandTakenJustBeforeTheDeadlineIsStillAnswered) {
  // The allocation side takes it but answers only after the 100 ms wait: once taken it is
  // executed, so the operator must hear its reply, not "withdrawn".
  OperatorLink link(runtime::monotonic_clock());
  link.set_accepting(true);
  FakeAllocation alloc(link, std::chrono::microseconds(500), std::chrono::milliseconds(250));
  const CommandReply r = link.submit(command(OperatorVerb::kKill, 3));
  EXPECT_EQ(r.id, 3u);
  EXPECT_EQ(link.counters().withdrawn.load(), 0u);
  EXPECT_EQ(alloc.taken(), 1);
}

TEST(OperatorLink, TheAllocationSideNeverTouchesTheHeap) {
  OperatorLink link(runtime::monotonic_clock());
  link.set_accepting(true);
  for (std::uint32_t id = 1; id <= 3; ++id) {
    CommandReply got;
    std::thread op([&] { got = link.submit(command(OperatorVerb::kGoto, id)); });
    while (link.counters().submitted.load() < id) std::this_thread::yield();
    // The operator thread now only polls the reply ring (no allocation): what the guard
    // counts here is take() and answer() on a queued command.
    OperatorCommand c;
    bool taken = false;
    std::size_t n = 0;
    {
      test::HeapGuard g;
      taken = link.take(c);
      CommandReply r;
      r.id = c.id;
      r.verb = c.verb;
      link.answer(r, 0, 1000, true);
      n = g.count();
    }
    op.join();
    EXPECT_TRUE(taken);
    EXPECT_EQ(n, 0u) << "take()/answer() allocated";
    EXPECT_EQ(got.id, id);
  }
}

TEST(OperatorLink, KillLatencyIsRecordedOnlyWhenTheTickWroteZeroRotorCommands) {
  OperatorLink link(runtime::monotonic_clock());
  CommandReply kill;
  kill.verb = OperatorVerb::kKill;
  link.answer(kill, 0, 2000000, false);  // accepted, but the HAL got a non-zero command
  EXPECT_EQ(link.kills_not_zero(), 1u);
  EXPECT_EQ(link.last_kill_to_zero_ns(), -1);
  CommandReply refused = kill;
  refused.refusal = CommandRefusal::kInvalidInMode;
  link.answer(refused, 0, 2000000, true);  // a refusal is no kill
  EXPECT_EQ(link.last_kill_to_zero_ns(), -1);
  // A real one: queued at its enqueue time (here the link's taken time 0, nothing taken yet),
  // released at 1.5 ms, written at 1.6 ms.
  link.answer(kill, 1500000, 1600000, true);
  EXPECT_EQ(link.last_kill_to_zero_ns(), 1600000);
  EXPECT_EQ(link.last_kill_queued_ns(), 1500000);
  EXPECT_EQ(link.last_kill_stage_ns(), 100000);
  runtime::HistogramSnapshot h;
  link.kill_to_zero().snapshot(h);
  EXPECT_EQ(h.n, 1u);
}

// ---- trajectory slots ------------------------------------------------------------------------

fs::path temp_file(const std::string& name, const std::string& text) {
  const fs::path d = fs::temp_directory_path() / ("omav_slots_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  const fs::path p = d / name;
  std::ofstream(p) << text;
  return p;
}

// 1 s at rest at (0, 0, 1), every 0.1 s: feasible for any vehicle that can hover.
std::string hover_csv() {
  std::string s = "t_s,x_m,y_m,z_m,qw,qx,qy,qz\n";
  for (int i = 0; i <= 10; ++i) s += std::to_string(0.1 * i) + ",0,0,1,1,0,0,0\n";
  return s;
}

RigidBodyParams body() {
  RigidBodyParams b;
  b.mass_kg = 4.0;
  return b;
}
nmpc::NmpcParams bounds() {
  nmpc::NmpcParams p;
  return p;
}

TEST(TrajectorySlotTable, LoadsIntoTheFirstSlotNeitherInUseNorJustCommanded) {
  TrajectorySlotTable t(3, body(), bounds());
  const std::string f = temp_file("hover.csv", hover_csv()).string();
  auto l = t.load(f, 0u, -1);
  ASSERT_EQ(l.slot, 0) << l.error;
  EXPECT_TRUE(t.slots().get(0)->valid());
  EXPECT_EQ(t.file(0), f);
  l = t.load(f, flight::slot_bit(0), 0);
  EXPECT_EQ(l.slot, 1) << l.error;
  l = t.load(f, flight::slot_bit(1), 0);  // 1 in use, 0 just commanded: 2
  EXPECT_EQ(l.slot, 2) << l.error;
  l = t.load(f, flight::slot_bit(0) | flight::slot_bit(1), 2);
  EXPECT_EQ(l.slot, -1);
  EXPECT_NE(l.error.find("no free trajectory slot"), std::string::npos) << l.error;
}

TEST(TrajectorySlotTable, ABadFileIsRefusedWithItsOwnErrorText) {
  TrajectorySlotTable t(2, body(), bounds());
  std::string csv = hover_csv();
  csv.replace(csv.find("\n0.200000,"), 10, "\n0.050000,");  // time goes back at line 4
  const std::string f = temp_file("back.csv", csv).string();
  const auto l = t.load(f, 0u, -1);
  EXPECT_EQ(l.slot, -1);
  EXPECT_EQ(l.error.rfind(f + ":4:", 0), 0u) << l.error;
  EXPECT_EQ(t.file(0), "") << "a refused file names no slot";
  const auto missing = t.load("/nonexistent/fig8.csv", 0u, -1);
  EXPECT_EQ(missing.slot, -1);
  EXPECT_NE(missing.error.find("/nonexistent/fig8.csv"), std::string::npos) << missing.error;
}

}  // namespace
}  // namespace omav::fc
