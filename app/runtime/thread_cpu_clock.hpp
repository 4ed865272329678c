#pragma once
// The clock of the NMPC's feedback deadline (nmpc.qp_feedback_budget_us, issue 14): the
// calling thread's CPU time (CLOCK_THREAD_CPUTIME_ID), µs, in the signature
// NmpcSolverBase::set_clock takes (core has no clock of its own). Thread CPU, not wall time:
// the budget bounds the solver's own work; preemption by other threads or processes is the
// scheduler's matter (SCHED_FIFO on the vehicle) and would otherwise end solves at random
// on a loaded host. Real-time safe: noexcept, no heap, one clock_gettime per call.
namespace omav::runtime {

/// CPU time of the calling thread [µs]; `ctx` is unused (may be null).
double thread_cpu_us(void* ctx) noexcept;

}  // namespace omav::runtime
