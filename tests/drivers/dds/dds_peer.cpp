// omav_dds_peer DOMAIN SECONDS — a second process for the wire tests (dds_wire_test.cpp):
// on the loopback-only configuration it opens every endpoint omav has (ros2_topics.hpp, in
// omav's directions), and for SECONDS (or until killed) publishes at 20 Hz
//   rt/omav/status    a DiagnosticStatus (level OK, name "omav", message "peer", one value)
//   rt/omav/odometry  the fixed state kPeerState below (as the plant bridge would)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include <diagnostic_msgs/msg/DiagnosticStatus.h>

#include "drivers/dds/dds_loopback.hpp"
#include "drivers/dds/odometry_conversion.hpp"
#include "drivers/dds/participant.hpp"
#include "tests/drivers/dds/dds_peer_state.hpp"

int main(int argc, char** argv) {
  using namespace omav::dds;
  if (argc != 3) {
    std::fprintf(stderr, "usage: omav_dds_peer DOMAIN SECONDS\n");
    return 2;
  }
  use_loopback_config();
  DdsParams params;
  params.domain_id = static_cast<std::uint32_t>(std::strtoul(argv[1], nullptr, 10));
  const double seconds = std::strtod(argv[2], nullptr);
  Participant p(params);
  std::vector<std::unique_ptr<Writer>> writers;
  std::vector<std::unique_ptr<Reader>> readers;
  Writer* status = nullptr;
  for (const TopicSpec* t : kAllTopics) {
    if (t->direction == Direction::kOut) {
      writers.push_back(std::make_unique<Writer>(p, *t));
      if (t == &kStatusTopic) status = writers.back().get();
    } else {
      readers.push_back(std::make_unique<Reader>(p, *t));
    }
  }
  // Odometry out, as a plant bridge publishes it (omav itself only reads this topic).
  Writer odom(p, kOdometryTopic);

  char name[] = "omav", message[] = "peer", hw[] = "omav_dds_peer", key[] = "mode", value[] = "idle";
  diagnostic_msgs_msg_dds__KeyValue_ kv{key, value};
  diagnostic_msgs_msg_dds__DiagnosticStatus_ st{};
  st.level = 0;
  st.name = name;
  st.message = message;
  st.hardware_id = hw;
  st.values = {1, 1, &kv, false};
  char world[] = "world", body[] = "base_link";
  nav_msgs_msg_dds__Odometry_ om;
  odometry_from_state(omav::test::peer_state(), omav::test::kPeerStamp_ns, world, body, om);

  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    status->write(&st);
    odom.write(&om);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}
