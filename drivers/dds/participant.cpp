#include "drivers/dds/participant.hpp"

#include "drivers/dds/ros2_names.hpp"

namespace omav::dds {

namespace {

// Cyclone returns a negative code or a handle: throw for the former.
dds_entity_t checked(dds_entity_t e, const std::string& what) {
  if (e < 0) throw DdsError(what, e);
  return e;
}

}  // namespace

DdsError::DdsError(const std::string& what, dds_return_t rc)
    : std::runtime_error(what + ": " + dds_strretcode(rc)), rc_(rc) {}

dds_qos_t* make_qos(const TopicSpec& spec, const DdsParams& params) {
  dds_qos_t* q = dds_create_qos();
  if (spec.reliability == Reliability::kReliable) {
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, params.reliable_depth);
  } else {
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, params.sensor_depth);
  }
  dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
  // Plain CDR (XCDR1, encapsulation CDR_LE), what rmw_cyclonedds_cpp writes and reads.
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  return q;
}

Participant::Participant(const DdsParams& params) : params_(params) {
  check_ros2_namespace(params.ns);
  if (params.domain_id > 232)
    throw DdsError("domain_id " + std::to_string(params.domain_id) + " (expected 0..232)",
                   DDS_RETCODE_BAD_PARAMETER);
  if (params.sensor_depth < 1 || params.reliable_depth < 1)
    throw DdsError("history depths must be >= 1", DDS_RETCODE_BAD_PARAMETER);
  participant_ = checked(dds_create_participant(params.domain_id, nullptr, nullptr),
                         "dds_create_participant(domain " + std::to_string(params.domain_id) + ")");
}

Participant::~Participant() { dds_delete(participant_); }

std::string Participant::dds_topic_name(const TopicSpec& spec) const {
  return ros2_topic_name(params_.ns, spec.name);
}

dds_entity_t Participant::create_topic(const TopicSpec& spec) const {
  const std::string name = dds_topic_name(spec);
  return checked(dds_create_topic(participant_, spec.type, name.c_str(), nullptr, nullptr),
                 "dds_create_topic(" + name + ")");
}

Writer::Writer(const Participant& p, const TopicSpec& spec) : spec_(spec) {
  topic_ = p.create_topic(spec);
  dds_qos_t* q = make_qos(spec, p.params());
  writer_ = dds_create_writer(p.handle(), topic_, q, nullptr);
  dds_delete_qos(q);
  if (writer_ < 0) {
    dds_delete(topic_);
    throw DdsError("dds_create_writer(" + p.dds_topic_name(spec) + ")", writer_);
  }
}

Writer::~Writer() {
  dds_delete(writer_);
  dds_delete(topic_);
}

bool Writer::write(const void* sample) noexcept {
  if (dds_write(writer_, sample) < 0) {
    ++errors_;
    return false;
  }
  return true;
}

std::uint32_t Writer::matched() const noexcept {
  dds_publication_matched_status_t s{};
  if (dds_get_publication_matched_status(writer_, &s) < 0) return 0;
  return s.current_count;
}

Reader::Reader(const Participant& p, const TopicSpec& spec) : spec_(spec) {
  topic_ = p.create_topic(spec);
  dds_qos_t* q = make_qos(spec, p.params());
  reader_ = dds_create_reader(p.handle(), topic_, q, nullptr);
  dds_delete_qos(q);
  if (reader_ < 0) {
    dds_delete(topic_);
    throw DdsError("dds_create_reader(" + p.dds_topic_name(spec) + ")", reader_);
  }
}

Reader::~Reader() {
  dds_delete(reader_);
  dds_delete(topic_);
}

bool Reader::wait(std::int64_t timeout_ns) const {
  const dds_entity_t ws = dds_create_waitset(dds_get_participant(reader_));
  const dds_entity_t rc = dds_create_readcondition(reader_, DDS_ANY_STATE);
  dds_waitset_attach(ws, rc, 0);
  const dds_return_t n = dds_waitset_wait(ws, nullptr, 0, timeout_ns);
  dds_delete(rc);
  dds_delete(ws);
  return n > 0;
}

std::uint32_t Reader::matched() const noexcept {
  dds_subscription_matched_status_t s{};
  if (dds_get_subscription_matched_status(reader_, &s) < 0) return 0;
  return s.current_count;
}

}  // namespace omav::dds
