#pragma once
//! \file dds.hpp
//! A small RAII layer over the Cyclone DDS C API (0.10): participant on a domain with an explicit
//! XML configuration, topics, writers and readers with the per-topic QoS presets, and a wait
//! set for bounded waits.
//!
//! Setup (constructors) throws skinaid::net::DdsError naming the entity and the DDS return
//! code text. Loop calls (write, take, wait) never throw, never allocate for fixed-size types
//! (and reuse the caller's buffers for strings and sequences where Cyclone can) and return
//! skinaid::Status:
//!   kOk        done (take: a sample was taken, see `taken`)
//!   kTimeout   wait: nothing arrived within the timeout
//!   kIoError   the DDS call failed (entity deleted, out of resources, ...)
//!   kNotReady  the entity is empty (moved from)

#include <dds/dds.h>

#include <cstdint>
#include <stdexcept>
#include <string>

#include "skinaid/core/status.hpp"

namespace skinaid::net {

//! A DDS setup call failed. what(): "<what>: <dds_strretcode(rc)> (rc)".
class DdsError : public std::runtime_error {
 public:
  DdsError(const std::string& what, dds_return_t rc);
  dds_return_t code() const noexcept { return rc_; }

 private:
  dds_return_t rc_;
};

//! "DDS_RETCODE_..." text for a return code (negative values); "ok" for >= 0.
std::string dds_error_text(dds_return_t rc);

//! Owns one dds_entity_t (deleted in the destructor). Move-only.
class Entity {
 public:
  Entity() noexcept = default;
  explicit Entity(dds_entity_t handle) noexcept : handle_(handle) {}
  ~Entity();
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t handle() const noexcept { return handle_; }
  bool valid() const noexcept { return handle_ > 0; }

 private:
  dds_entity_t handle_ = 0;
};

//! QoS presets, one per kind of topic (see topics.hpp for which topic uses which).
//!   command:  best effort, keep last 1, volatile, lifespan = TTL, deadline = 2 command periods;
//!             a late sample is useless, a resend would be older than the next command.
//!   feedback: reliable, keep last `depth`, volatile; the operator wants the newest state.
//!   state:    reliable, keep last 1, transient local (late joiners get the last sample).
//!   bulk:     best effort, keep last 1 (point clouds, images: newest or nothing).
class Qos {
 public:
  //! Empty QoS (Cyclone defaults). Throws DdsError when the QoS object cannot be created.
  Qos();
  ~Qos();
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  Qos(Qos&& other) noexcept : qos_(other.qos_) { other.qos_ = nullptr; }

  //! \param ttl lifespan of a command sample [s] (> 0)  \param deadline [s] (> 0)
  static Qos command(double ttl, double deadline);
  //! \param depth history depth [samples] (>= 1)
  static Qos feedback(int depth = 1);
  static Qos state();
  static Qos bulk();

  //! Setters; durations in [s]. Invalid values (<= 0, NaN) throw std::invalid_argument.
  Qos& reliable(bool on, double max_blocking = 0.1);
  Qos& keep_last(int depth);
  Qos& lifespan(double seconds);
  Qos& deadline(double seconds);
  Qos& transient_local();
  //! Add a partition (used to keep tests and sessions apart).
  Qos& partition(const std::string& name);

  const dds_qos_t* get() const noexcept { return qos_; }

 private:
  dds_qos_t* qos_ = nullptr;
};

//! Convert [s] to dds_duration_t [ns]; NaN/negative throw std::invalid_argument.
dds_duration_t to_duration(double seconds);

//! A participant on a domain. The domain is created in this process with `config_xml` (a
//! CYCLONEDDS_URI-style XML string or file://path) the first time a participant for that id is
//! made; later participants on the same id share it (the first configuration applies). With an
//! empty config the CYCLONEDDS_URI environment variable (or Cyclone's defaults) is used.
class Participant {
 public:
  //! \param domain_id 0..230  \param config_xml see above
  //! Throws ConfigError for a bad id, DdsError when Cyclone refuses the domain or participant.
  Participant(std::uint32_t domain_id, const std::string& config_xml,
              const std::string& partition = "");
  ~Participant();
  Participant(Participant&&) noexcept = default;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const noexcept { return participant_.handle(); }
  std::uint32_t domain_id() const noexcept { return domain_id_; }
  //! Partition for publishers/subscribers made from this participant ("" = default).
  const std::string& partition() const noexcept { return partition_; }
  //! The publisher / subscriber carrying the partition (created on first use at setup).
  dds_entity_t publisher() const noexcept { return publisher_.handle(); }
  dds_entity_t subscriber() const noexcept { return subscriber_.handle(); }

 private:
  std::uint32_t domain_id_ = 0;
  std::string partition_;
  bool owns_domain_ref_ = false;
  Entity participant_;
  Entity publisher_;
  Entity subscriber_;
};

//! A topic: name + type descriptor (generated by idlc).
class Topic {
 public:
  //! Throws DdsError naming the topic on failure (e.g. same name, other type).
  Topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
        const std::string& name, const Qos* qos = nullptr);
  dds_entity_t handle() const noexcept { return topic_.handle(); }
  const std::string& name() const noexcept { return name_; }

 private:
  std::string name_;
  Entity topic_;
};

//! Untyped writer; see TypedWriter for the typed convenience.
class Writer {
 public:
  Writer(const Participant& participant, const Topic& topic, const Qos& qos);
  dds_entity_t handle() const noexcept { return writer_.handle(); }
  //! Publish one sample (a pointer to the idlc-generated struct). Loop-safe.
  Status write(const void* sample) noexcept;
  //! Publish with an explicit source timestamp [ns since the Unix epoch]. Loop-safe.
  Status write(const void* sample, dds_time_t source_time) noexcept;
  //! Number of matched readers, or -1 on error (setup / diagnostics).
  int matched_readers() const noexcept;

 private:
  std::string topic_name_;
  Entity writer_;
};

//! What came with a taken sample.
struct SampleMeta {
  dds_time_t source_time = 0;     //!< writer's source timestamp [ns since the Unix epoch]
  dds_time_t reception_time = 0;  //!< local arrival (0 when Cyclone does not report it) [ns]
  bool valid_data = false;        //!< false for dispose/unregister notifications
  //! Instance handle of the writer that sent the sample (for participant_of()).
  dds_instance_handle_t publication = 0;
};

//! Untyped reader.
class Reader {
 public:
  Reader(const Participant& participant, const Topic& topic, const Qos& qos);
  dds_entity_t handle() const noexcept { return reader_.handle(); }
  //! Take at most one sample into `*sample` (an idlc struct, zero-initialised or from an
  //! earlier take: Cyclone reuses its strings/sequences). `taken` tells whether one was there;
  //! samples without valid data (dispose notices) are skipped. Loop-safe.
  Status take(void* sample, bool& taken, SampleMeta* meta = nullptr) noexcept;
  //! Number of matched writers, or -1 on error.
  int matched_writers() const noexcept;
  //! Instance handle of the participant that owns the matched writer `publication` (from
  //! SampleMeta), or 0 when unknown. Asks Cyclone's discovery data, which allocates: call it
  //! once per new writer and cache the answer.
  dds_instance_handle_t participant_of(dds_instance_handle_t publication) const noexcept;
  //! Number of samples in the reader cache (peeked, not taken), -1 on error. Diagnostics/tests.
  int available() const noexcept;

 private:
  std::string topic_name_;
  Entity reader_;
};

//! Wait set over readers ("data available") and a guard condition that other threads can
//! trigger to wake the waiter.
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant);
  //! Wake on data in `reader` (setup). Throws DdsError.
  void attach(const Reader& reader);
  //! Block up to `timeout` [s] for data or the guard. kOk when woken, kTimeout otherwise.
  Status wait(double timeout) noexcept;
  //! Wake a wait() from another thread (signal-safe enough for shutdown). Loop-safe.
  void wake() noexcept;

 private:
  Entity waitset_;
  Entity guard_;
};

//! Wall clock as DDS time [ns since the Unix epoch] (dds_time()).
inline dds_time_t wall_time_ns() noexcept {
  return dds_time();
}

}  // namespace skinaid::net
