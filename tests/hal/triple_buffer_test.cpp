#include "hal/triple_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <thread>

#include "tests/support/alloc_counter.hpp"

namespace omav::hal {
namespace {

struct Sample {
  std::uint64_t seq{0};
  std::array<std::uint64_t, 32> payload{};  // every entry == seq * 7 + index when untorn
};

Sample make(std::uint64_t seq) {
  Sample s;
  s.seq = seq;
  for (std::size_t i = 0; i < s.payload.size(); ++i) s.payload[i] = seq * 7 + i;
  return s;
}

TEST(TripleBuffer, ReaderSeesNothingBeforeTheFirstWrite) {
  TripleBuffer<int> b(5);
  int out = 0;
  EXPECT_FALSE(b.read(out));
  EXPECT_EQ(out, 0);
  EXPECT_EQ(b.front(), 5);
}

TEST(TripleBuffer, ReaderGetsTheNewestOfSeveralWritesOnce) {
  TripleBuffer<int> b;
  b.write(1);
  b.write(2);
  b.write(3);
  int out = 0;
  EXPECT_TRUE(b.read(out));
  EXPECT_EQ(out, 3);
  EXPECT_FALSE(b.read(out));  // nothing new
  EXPECT_EQ(b.front(), 3);    // but the newest stays readable in place
  b.write(4);
  EXPECT_TRUE(b.read(out));
  EXPECT_EQ(out, 4);
  EXPECT_EQ(b.writes(), 4u);
}

TEST(TripleBuffer, InPlaceWriteAndReadDoNotAllocate) {
  TripleBuffer<Sample> b;
  test::HeapGuard g;
  for (std::uint64_t k = 1; k <= 100; ++k) {
    b.back() = make(k);
    b.publish();
    ASSERT_TRUE(b.update());
    ASSERT_EQ(b.front().seq, k);
  }
  EXPECT_EQ(g.count(), 0u);
}

// One writer and one reader hammering the buffer concurrently (run under ThreadSanitizer by
// tools/omav-sanitize): every value read must be a complete, untorn write, and sequence
// numbers seen by the reader never go backwards.
TEST(TripleBuffer, ConcurrentWriterAndReaderNeverTearOrGoBackwards) {
  TripleBuffer<Sample> b;
  constexpr std::uint64_t kWrites = 200000;
  std::atomic<bool> done{false};
  std::uint64_t torn = 0, backwards = 0, reads = 0, last = 0;

  std::thread reader([&] {
    Sample s;
    for (;;) {
      const bool writer_done = done.load(std::memory_order_acquire);
      if (!b.read(s)) {
        if (writer_done) break;  // every write happened before: nothing is pending
        continue;
      }
      ++reads;
      for (std::size_t i = 0; i < s.payload.size(); ++i)
        if (s.payload[i] != s.seq * 7 + i) ++torn;
      if (s.seq < last) ++backwards;
      last = s.seq;
    }
  });
  for (std::uint64_t k = 1; k <= kWrites; ++k) b.write(make(k));
  done.store(true, std::memory_order_release);
  reader.join();

  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_GT(reads, 0u);
  EXPECT_EQ(last, kWrites);  // the final write is always delivered
}

}  // namespace
}  // namespace omav::hal
