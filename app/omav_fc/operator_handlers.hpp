#pragma once
// omav_fc's command mode (issue 12, docs/operator-protocol.md): the handlers behind the operator
// socket and the DDS command thread (both non-real-time; they may allocate), and the telemetry
// thread's status snapshot they read.
//   command_handler        a command: `track FILE` loaded and validated into a free trajectory
//                          slot, then through the OperatorLink to the allocation thread
//   track_samples_handler  a trajectory from command/trajectory (DDS): into a free slot, then track
//   status_snapshot / status_handler  the board the telemetry thread publishes (`status`)
//   publish_status         the telemetry (main) thread's side of that board
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/omav_fc/fc_flight.hpp"

namespace omav::fc {

flight::CommandReply command_handler(Flight& f, const flight::OperatorCommand& c);
flight::CommandReply track_samples_handler(Flight& f, const std::string& name, const TrajectorySample* samples,
                                           std::size_t n, SampleColumns columns, std::int64_t t0_ns);
ops::StatusSnapshot status_snapshot(Flight& f);
std::string status_handler(Flight& f);
void publish_status(Flight& f, const flight::FlightStatus& st, double t_s);

}  // namespace omav::fc
