#include "app/ops/operator_server.hpp"

#include "app/ops/command_text.hpp"

#include <exception>

namespace omav::ops {

namespace {
std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }
// The request as logged: control bytes shown as '?' (a request cannot forge log lines).
std::string printable(std::string_view s) {
  std::string out(s);
  for (auto& ch : out)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) ch = '?';
  return out;
}
}  // namespace

std::string OperatorServer::handle_line(std::string_view line, const drivers::ops::PeerCredentials& peer) {
  std::string reply;
  const ParsedCommand p = parse_command(line);
  if (!p.ok()) {
    reply = refusal_text(wire_reason(p.error), p.message) + "\n";
  } else if (p.command.verb == flight::OperatorVerb::kTrack && p.command.track_file[0] != '/') {
    reply = refusal_text(to_string(flight::CommandRefusal::kBadArgument),
                         std::string("track: FILE must be an absolute path over the socket, got ") +
                             p.command.track_file + " (omav_ctl makes a relative FILE absolute)") +
            "\n";
  } else {
    flight::OperatorCommand c = p.command;
    c.id = next_id_++;
    if (next_id_ == 0) next_id_ = 1;
    if (c.verb == flight::OperatorVerb::kStatus) {
      if (!status_)
        reply = refusal_text(wire::kUnavailable, "no status source is connected") + "\n";
      else
        reply = "accepted status id=" + std::to_string(c.id) + "\n" + status_();
    } else if (!command_) {
      reply = refusal_text(wire::kUnavailable, "no command handler is connected") + "\n";
    } else {
      try {
        flight::CommandReply r = command_(c);
        if (r.id == 0) r.id = c.id;
        if (r.verb == flight::OperatorVerb::kNone) r.verb = c.verb;
        reply = reply_text(r) + "\n";
      } catch (const HandlerUnavailable& e) {
        reply = refusal_text(wire::kUnavailable, e.what()) + "\n";
      } catch (const std::exception& e) {
        reply = refusal_text(wire::kUnavailable, std::string("the command handler failed: ") + e.what()) + "\n";
      }
    }
  }
  if (reply.empty() || reply.back() != '\n') reply += '\n';
  if (log_)
    log_("operator: uid " + std::to_string(peer.uid) + " pid " + std::to_string(peer.pid) + ": " +
         printable(line) + " -> " + first_line(reply));
  return reply;
}

bool OperatorServer::start(const drivers::ops::UnixCommandServerParams& params, std::string* error) {
  return server_.start(
      params, [this](std::string_view line, const drivers::ops::PeerCredentials& peer) { return handle_line(line, peer); },
      error);
}

}  // namespace omav::ops
