#pragma once
// A DDS domain participant speaking ROS 2 (docs/ros2-wire.md), and its typed endpoints.
// Lifecycle: construct the Participant and its Writers/Readers at start-up (they allocate and
// throw DdsError naming the entity and Cyclone's return code); write()/take() run on a
// non-real-time thread (Cyclone allocates and locks inside): never call them from the
// allocation or NMPC threads. Exchange with those threads goes through the fixed-size plain
// structs of the conversions (odometry_conversion.hpp, trajectory_conversion.hpp).
// Endpoints hold the participant's handle: destroy them before the Participant.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <dds/dds.h>

#include "drivers/dds/dds_params.hpp"
#include "drivers/dds/ros2_topics.hpp"

namespace omav::dds {

/// A Cyclone call that failed: "what: dds_strretcode(rc)".
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc);
  dds_return_t code() const noexcept { return rc_; }

 private:
  dds_return_t rc_;
};

/// The QoS of an endpoint of `spec` (see ros2_topics.hpp); the caller owns the result
/// (dds_delete_qos).
dds_qos_t* make_qos(const TopicSpec& spec, const DdsParams& params);

class Participant {
 public:
  /// Joins domain params.domain_id (after check_ros2_namespace(params.ns)). Cyclone reads
  /// CYCLONEDDS_URI now: tests and tools call use_loopback_config() first (dds_loopback.hpp).
  explicit Participant(const DdsParams& params);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const noexcept { return participant_; }
  const DdsParams& params() const noexcept { return params_; }
  /// rt/<ns>/<spec.name>
  std::string dds_topic_name(const TopicSpec& spec) const;
  /// A topic entity of this participant for spec (a new handle on every call).
  dds_entity_t create_topic(const TopicSpec& spec) const;

 private:
  DdsParams params_;
  dds_entity_t participant_{0};
};

/// A data writer of one topic. T is the idlc type of spec.type (e.g. nav_msgs_msg_dds__Odometry_).
class Writer {
 public:
  Writer(const Participant& p, const TopicSpec& spec);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  /// Publishes one sample (a struct of spec.type; its strings and sequences may point into
  /// the caller's memory). False on a Cyclone error (counted in errors()). Not real-time.
  bool write(const void* sample) noexcept;
  /// Readers matched now (publication-matched status).
  std::uint32_t matched() const noexcept;
  std::uint64_t errors() const noexcept { return errors_; }
  dds_entity_t handle() const noexcept { return writer_; }
  dds_entity_t topic() const noexcept { return topic_; }
  const TopicSpec& spec() const noexcept { return spec_; }

 private:
  const TopicSpec& spec_;
  dds_entity_t topic_{0};
  dds_entity_t writer_{0};
  std::uint64_t errors_{0};
};

/// A data reader of one topic.
class Reader {
 public:
  Reader(const Participant& p, const TopicSpec& spec);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  /// Takes every sample waiting (loaned from Cyclone, returned before this returns) and calls
  /// f(const T&, const dds_sample_info_t&) for each one with valid data; the sample is valid
  /// only inside f. Returns how many f saw; -1 on a Cyclone error. Not real-time.
  template <class T, class F>
  int take(F&& f) {
    constexpr int kBatch = 16;
    int seen = 0;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(reader_, samples, infos, kBatch, kBatch);
      if (n < 0) {
        ++errors_;
        return -1;
      }
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          f(*static_cast<const T*>(samples[i]), infos[i]);
          ++seen;
        }
      }
      if (n > 0) dds_return_loan(reader_, samples, n);
      if (n < kBatch) return seen;
    }
  }
  /// Waits up to timeout_ns for data to arrive (true) — for tests and non-RT loops.
  bool wait(std::int64_t timeout_ns) const;
  /// Writers matched now (subscription-matched status).
  std::uint32_t matched() const noexcept;
  std::uint64_t errors() const noexcept { return errors_; }
  dds_entity_t handle() const noexcept { return reader_; }
  dds_entity_t topic() const noexcept { return topic_; }
  const TopicSpec& spec() const noexcept { return spec_; }

 private:
  const TopicSpec& spec_;
  dds_entity_t topic_{0};
  dds_entity_t reader_{0};
  std::uint64_t errors_{0};
};

}  // namespace omav::dds
