#pragma once
// SIGINT/SIGTERM → a flag the real-time threads poll (async-signal-safe: the handler only
// stores to a lock-free atomic). The failsafe machine turns it into an orderly disarm.
#include <atomic>

namespace omav::runtime {

/// Install handlers for SIGINT and SIGTERM (start-up only). Returns false on failure.
bool install_shutdown_handlers() noexcept;
/// True once SIGINT or SIGTERM arrived (or request_shutdown() was called). Real-time safe.
bool shutdown_requested() noexcept;
/// The signal that requested shutdown (0 if none / programmatic).
int shutdown_signal() noexcept;
void request_shutdown() noexcept;
/// Clear (tests only).
void reset_shutdown() noexcept;

}  // namespace omav::runtime
