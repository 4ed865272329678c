#include "app/runtime/signals.hpp"

#include <csignal>

namespace omav::runtime {
namespace {
std::atomic<bool> g_shutdown{false};
std::atomic<int> g_signal{0};
static_assert(std::atomic<bool>::is_always_lock_free, "signal flag must be lock-free");

extern "C" void omav_on_shutdown_signal(int sig) {
  g_signal.store(sig, std::memory_order_relaxed);
  g_shutdown.store(true, std::memory_order_release);
}
}  // namespace

bool install_shutdown_handlers() noexcept {
  struct sigaction sa {};
  sa.sa_handler = &omav_on_shutdown_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  return sigaction(SIGINT, &sa, nullptr) == 0 && sigaction(SIGTERM, &sa, nullptr) == 0;
}
bool shutdown_requested() noexcept { return g_shutdown.load(std::memory_order_acquire); }
int shutdown_signal() noexcept { return g_signal.load(std::memory_order_relaxed); }
void request_shutdown() noexcept { g_shutdown.store(true, std::memory_order_release); }
void reset_shutdown() noexcept {
  g_shutdown.store(false, std::memory_order_release);
  g_signal.store(0, std::memory_order_relaxed);
}

}  // namespace omav::runtime
