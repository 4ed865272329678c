#include "app/runtime/build_isa.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace omav::runtime {
namespace {

bool has_sse_and_avx_only(const char* name) { return std::strcmp(name, "sse4.2") == 0 || std::strcmp(name, "avx") == 0; }
bool has_nothing(const char*) { return false; }
bool has_everything(const char*) { return true; }

TEST(BuildIsa, NamesEveryRequiredExtensionTheCpuLacksInOrder) {
  EXPECT_EQ(isa_missing(" sse4.2 avx avx2 fma", &has_sse_and_avx_only), "avx2 fma");
  EXPECT_EQ(isa_missing("avx2", &has_nothing), "avx2");
  EXPECT_EQ(isa_missing(" avx2  fma ", &has_everything), "");
  EXPECT_EQ(isa_missing("", &has_nothing), "");  // a baseline build needs nothing
}

TEST(BuildIsa, TheFixedBufferFormCountsAllAndTruncatesTheText) {
  char buf[8];
  EXPECT_EQ(isa_missing(" avx avx2 fma avx512f", &has_nothing, buf, sizeof buf), 4);
  EXPECT_STREQ(buf, "avx avx");  // 7 characters and the NUL
  char one[1];
  EXPECT_EQ(isa_missing("avx2", &has_nothing, one, sizeof one), 1);
  EXPECT_STREQ(one, "");
}

// The build these tests run in was made on this machine, so whatever it needs this CPU has:
// otherwise the load-time check would have stopped the process before main.
TEST(BuildIsa, ThisCpuHasWhatThisBuildNeeds) {
  EXPECT_EQ(build_isa_missing_here(), "") << "required: [" << build_isa_required() << " ]";
}

}  // namespace
}  // namespace omav::runtime
