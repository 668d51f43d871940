// RAII layer over the Cyclone DDS C API (include/skinaid/net/dds.hpp).
#include "skinaid/net/dds.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#include "skinaid/core/diagnostics.hpp"

namespace skinaid::net {

namespace {

// Domains created by this process, reference-counted over the participants using them, so
// deleting one participant does not tear down a domain another still uses.
struct DomainRef {
  dds_entity_t domain = 0;
  int users = 0;
};

std::mutex& domain_mutex() {
  static std::mutex m;
  return m;
}

std::map<std::uint32_t, DomainRef>& domains() {
  static std::map<std::uint32_t, DomainRef> d;
  return d;
}

dds_entity_t check(dds_entity_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(what, rc);
  return rc;
}

}  // namespace

DdsError::DdsError(const std::string& what, dds_return_t rc)
    : std::runtime_error(what + ": " + dds_error_text(rc) + " (" + std::to_string(rc) + ")"),
      rc_(rc) {}

std::string dds_error_text(dds_return_t rc) {
  if (rc >= 0) return "ok";
  const char* text = dds_strretcode(rc);
  return text != nullptr ? std::string(text) : std::string("unknown DDS error");
}

Entity::~Entity() {
  if (handle_ > 0) (void)dds_delete(handle_);
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) (void)dds_delete(handle_);
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

dds_duration_t to_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0)
    throw std::invalid_argument("DDS duration must be a finite number of seconds >= 0, got " +
                                std::to_string(seconds));
  return static_cast<dds_duration_t>(std::llround(seconds * 1e9));
}

// ---- Qos ----

Qos::Qos() : qos_(dds_create_qos()) {
  if (qos_ == nullptr) throw DdsError("dds_create_qos", DDS_RETCODE_OUT_OF_RESOURCES);
}

Qos::~Qos() {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos& Qos::reliable(bool on, double max_blocking) {
  if (on)
    dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, to_duration(max_blocking));
  else
    dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}

Qos& Qos::keep_last(int depth) {
  if (depth < 1)
    throw std::invalid_argument("DDS history depth must be >= 1, got " + std::to_string(depth));
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}

Qos& Qos::lifespan(double seconds) {
  if (!(seconds > 0.0))
    throw std::invalid_argument("DDS lifespan must be > 0 s, got " + std::to_string(seconds));
  dds_qset_lifespan(qos_, to_duration(seconds));
  return *this;
}

Qos& Qos::deadline(double seconds) {
  if (!(seconds > 0.0))
    throw std::invalid_argument("DDS deadline must be > 0 s, got " + std::to_string(seconds));
  dds_qset_deadline(qos_, to_duration(seconds));
  return *this;
}

Qos& Qos::transient_local() {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  return *this;
}

Qos& Qos::partition(const std::string& name) {
  dds_qset_partition1(qos_, name.c_str());
  return *this;
}

Qos Qos::command(double ttl, double deadline_s) {
  Qos q;
  q.reliable(false).keep_last(1).lifespan(ttl).deadline(deadline_s);
  return q;
}

Qos Qos::feedback(int depth) {
  Qos q;
  q.reliable(true).keep_last(depth);
  return q;
}

Qos Qos::state() {
  Qos q;
  q.reliable(true).keep_last(1).transient_local();
  return q;
}

Qos Qos::bulk() {
  Qos q;
  q.reliable(false).keep_last(1);
  return q;
}

// ---- Participant ----

Participant::Participant(std::uint32_t domain_id, const std::string& config_xml,
                         const std::string& partition)
    : domain_id_(domain_id), partition_(partition) {
  if (domain_id > 230)
    throw ConfigError(SourceLoc{"<dds>", 0, 0},
                      "DDS domain id must be 0..230, got " + std::to_string(domain_id));
  const std::string what = "DDS domain " + std::to_string(domain_id);
  {
    std::lock_guard<std::mutex> lock(domain_mutex());
    DomainRef& ref = domains()[domain_id];
    if (ref.users == 0) {
      const dds_entity_t d =
          dds_create_domain(domain_id, config_xml.empty() ? nullptr : config_xml.c_str());
      if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) {
        domains().erase(domain_id);
        throw DdsError(what + ": cannot create the domain with the given configuration", d);
      }
      ref.domain = d > 0 ? d : 0;  // PRECONDITION_NOT_MET: made implicitly elsewhere; share it
    }
    ++ref.users;
    owns_domain_ref_ = true;
  }
  try {
    participant_ = Entity(check(dds_create_participant(domain_id, nullptr, nullptr),
                                what + ": dds_create_participant"));
    Qos pq;
    if (!partition_.empty()) pq.partition(partition_);
    publisher_ = Entity(check(dds_create_publisher(participant_.handle(), pq.get(), nullptr),
                              what + ": dds_create_publisher"));
    subscriber_ = Entity(check(dds_create_subscriber(participant_.handle(), pq.get(), nullptr),
                               what + ": dds_create_subscriber"));
  } catch (...) {
    subscriber_ = Entity();
    publisher_ = Entity();
    participant_ = Entity();
    std::lock_guard<std::mutex> lock(domain_mutex());
    DomainRef& ref = domains()[domain_id];
    if (--ref.users == 0) {
      if (ref.domain > 0) (void)dds_delete(ref.domain);
      domains().erase(domain_id);
    }
    owns_domain_ref_ = false;
    throw;
  }
}

Participant::~Participant() {
  if (!participant_.valid()) return;
  subscriber_ = Entity();
  publisher_ = Entity();
  participant_ = Entity();
  if (!owns_domain_ref_) return;
  std::lock_guard<std::mutex> lock(domain_mutex());
  auto it = domains().find(domain_id_);
  if (it == domains().end()) return;
  if (--it->second.users == 0) {
    if (it->second.domain > 0) (void)dds_delete(it->second.domain);
    domains().erase(it);
  }
}

// ---- Topic ----

Topic::Topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
             const std::string& name, const Qos* qos)
    : name_(name) {
  if (descriptor == nullptr) throw std::invalid_argument("DDS topic '" + name + "': no type");
  topic_ = Entity(check(dds_create_topic(participant.handle(), descriptor, name.c_str(),
                                         qos != nullptr ? qos->get() : nullptr, nullptr),
                        "DDS topic '" + name + "' (type " + descriptor->m_typename + ")"));
}

// ---- Writer ----

Writer::Writer(const Participant& participant, const Topic& topic, const Qos& qos)
    : topic_name_(topic.name()) {
  writer_ =
      Entity(check(dds_create_writer(participant.publisher(), topic.handle(), qos.get(), nullptr),
                   "DDS writer on '" + topic.name() + "'"));
}

Status Writer::write(const void* sample) noexcept {
  if (!writer_.valid()) return Status::kNotReady;
  return dds_write(writer_.handle(), sample) < 0 ? Status::kIoError : Status::kOk;
}

Status Writer::write(const void* sample, dds_time_t source_time) noexcept {
  if (!writer_.valid()) return Status::kNotReady;
  return dds_write_ts(writer_.handle(), sample, source_time) < 0 ? Status::kIoError : Status::kOk;
}

int Writer::matched_readers() const noexcept {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer_.handle(), &st) < 0) return -1;
  return static_cast<int>(st.current_count);
}

// ---- Reader ----

Reader::Reader(const Participant& participant, const Topic& topic, const Qos& qos)
    : topic_name_(topic.name()) {
  reader_ =
      Entity(check(dds_create_reader(participant.subscriber(), topic.handle(), qos.get(), nullptr),
                   "DDS reader on '" + topic.name() + "'"));
}

Status Reader::take(void* sample, bool& taken, SampleMeta* meta) noexcept {
  taken = false;
  if (!reader_.valid()) return Status::kNotReady;
  for (;;) {
    void* buf[1] = {sample};
    dds_sample_info_t info;
    const dds_return_t n = dds_take(reader_.handle(), buf, &info, 1, 1);
    if (n < 0) return Status::kIoError;
    if (n == 0) return Status::kOk;
    if (!info.valid_data) continue;  // dispose / unregister notice: nothing to act on
    taken = true;
    if (meta != nullptr) {
      meta->source_time = info.source_timestamp;
      meta->reception_time = 0;
      meta->valid_data = true;
      meta->publication = info.publication_handle;
    }
    return Status::kOk;
  }
}

dds_instance_handle_t Reader::participant_of(dds_instance_handle_t publication) const noexcept {
  if (!reader_.valid() || publication == 0) return 0;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader_.handle(), publication);
  if (ep == nullptr) return 0;
  const dds_instance_handle_t p = ep->participant_instance_handle;
  dds_builtintopic_free_endpoint(ep);
  return p;
}

int Reader::matched_writers() const noexcept {
  dds_subscription_matched_status_t st;
  if (dds_get_subscription_matched_status(reader_.handle(), &st) < 0) return -1;
  return static_cast<int>(st.current_count);
}

int Reader::available() const noexcept {
  void* buf[16] = {nullptr};
  dds_sample_info_t info[16];
  const dds_return_t n = dds_read(reader_.handle(), buf, info, 16, 16);
  if (n < 0) return -1;
  if (n > 0) (void)dds_return_loan(reader_.handle(), buf, n);
  return static_cast<int>(n);
}

// ---- WaitSet ----

WaitSet::WaitSet(const Participant& participant) {
  waitset_ = Entity(check(dds_create_waitset(participant.handle()), "DDS waitset"));
  guard_ = Entity(check(dds_create_guardcondition(participant.handle()), "DDS guard condition"));
  check(dds_waitset_attach(waitset_.handle(), guard_.handle(), 0), "DDS waitset attach guard");
}

void WaitSet::attach(const Reader& reader) {
  const dds_entity_t cond =
      check(dds_create_readcondition(reader.handle(), DDS_ANY_STATE), "DDS read condition");
  check(dds_waitset_attach(waitset_.handle(), cond, reader.handle()), "DDS waitset attach");
}

Status WaitSet::wait(double timeout) noexcept {
  if (!waitset_.valid()) return Status::kNotReady;
  if (!std::isfinite(timeout) || timeout < 0.0) return Status::kInvalidArgument;
  const dds_return_t n =
      dds_waitset_wait(waitset_.handle(), nullptr, 0, static_cast<dds_duration_t>(timeout * 1e9));
  if (n < 0) return Status::kIoError;
  if (n == 0) return Status::kTimeout;
  bool triggered = false;
  (void)dds_take_guardcondition(guard_.handle(), &triggered);
  return Status::kOk;
}

void WaitSet::wake() noexcept {
  (void)dds_set_guardcondition(guard_.handle(), true);
}

}  // namespace skinaid::net
