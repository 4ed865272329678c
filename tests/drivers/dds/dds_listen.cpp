// omav_dds_listen DOMAIN SECONDS — the ROS 2 side of a DDS load run (tools/omav jitter --dds):
// a second process on the loopback-only configuration with a reader of every topic omav_fc
// publishes (ros2_topics.hpp, direction out: status, predicted_path, reference, wrench,
// disturbance, actuators, command/reply), so each of omav_fc's writes crosses the loopback
// socket as it would to RViz or `ros2 topic echo`. Takes everything for SECONDS, then prints
// one line `listen: <topic>=<samples> ...` and exits 0 (2 on bad arguments).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "drivers/dds/dds_loopback.hpp"
#include "drivers/dds/participant.hpp"

int main(int argc, char** argv) {
  using namespace omav::dds;
  if (argc != 3) {
    std::fprintf(stderr, "usage: omav_dds_listen DOMAIN SECONDS\n");
    return 2;
  }
  use_loopback_config();
  DdsParams params;
  params.domain_id = static_cast<std::uint32_t>(std::strtoul(argv[1], nullptr, 10));
  const double seconds = std::strtod(argv[2], nullptr);
  if (!(seconds > 0.0)) {
    std::fprintf(stderr, "omav_dds_listen: SECONDS '%s': expected a number > 0\n", argv[2]);
    return 2;
  }
  Participant p(params);
  std::vector<std::unique_ptr<Reader>> readers;
  for (const TopicSpec* t : kAllTopics)
    if (t->direction == Direction::kOut) readers.push_back(std::make_unique<Reader>(p, *t));
  std::vector<unsigned long long> n(readers.size(), 0);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    for (std::size_t i = 0; i < readers.size(); ++i)
      readers[i]->take<char>([&](const char&, const dds_sample_info_t&) { ++n[i]; });  // deserialised, counted
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::printf("listen:");
  for (std::size_t i = 0; i < readers.size(); ++i) std::printf(" %s=%llu", readers[i]->spec().name, n[i]);
  std::printf("\n");
  return 0;
}
