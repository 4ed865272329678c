#include "app/runtime/signals.hpp"

#include <gtest/gtest.h>

#include <csignal>

namespace omav::runtime {
namespace {

TEST(Signals, SigtermAndSigintRequestShutdown) {
  ASSERT_TRUE(install_shutdown_handlers());
  for (int sig : {SIGTERM, SIGINT}) {
    reset_shutdown();
    EXPECT_FALSE(shutdown_requested());
    std::raise(sig);
    EXPECT_TRUE(shutdown_requested());
    EXPECT_EQ(shutdown_signal(), sig);
  }
  reset_shutdown();
}

}  // namespace
}  // namespace omav::runtime
