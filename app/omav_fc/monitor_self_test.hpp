#pragma once
// omav_fc --self-test-monitors (app/omav_fc/main.cpp).

namespace omav::fc {

/// Proves the heap and lock hooks see a monitored thread's allocations and lock acquisitions
/// (so a zero in a flight run means something); prints one JSON line, returns 0.
int self_test_monitors();

}  // namespace omav::fc
