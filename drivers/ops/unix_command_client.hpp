#pragma once
// The client side of drivers/ops/unix_command_server.hpp: connect, send one line, read the
// reply until the server closes, all within one deadline. Used by omav_ctl and the tests.
// Blocking (poll with the remaining time); not for real-time threads.
#include <cstdint>
#include <string>

namespace omav::drivers::ops {

enum class RequestStatus : std::uint8_t {
  kOk = 0,        // a reply ending in '\n' arrived and the server closed
  kConnectFailed, // no socket file, no server, permission denied, path too long
  kBroken,        // connected, but the connection ended before a complete reply
  kTimeout,       // no complete reply within the deadline
};
const char* to_string(RequestStatus s) noexcept;

struct RequestResult {
  RequestStatus status{RequestStatus::kConnectFailed};
  std::string reply;   // what arrived (complete when kOk)
  std::string error;   // "PATH: what went wrong" when not kOk
};

/// Send `line` (a '\n' is appended) to the server at `socket_path` and wait at most
/// `timeout_s` for the whole exchange. Replies longer than max_reply_bytes are cut (kBroken).
RequestResult request(const std::string& socket_path, const std::string& line, double timeout_s,
                      std::size_t max_reply_bytes = 65536);

}  // namespace omav::drivers::ops
