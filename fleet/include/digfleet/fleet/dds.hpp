#pragma once
// RAII over the Cyclone DDS C API: a domain configuration, participant, topic, reader, writer and
// waitset, each owning its dds_entity_t and deleting it in its destructor. Return codes become
// Errors here, once ("dds_create_writer(rt/digfleet/command): not allowed by security"), so
// nothing above this layer sees a C return code. The header does not include dds/dds.h.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "digfleet/core/result.hpp"

struct dds_topic_descriptor;

namespace digfleet::fleet {

// DDS Security files (made by fleet/security/make-test-pki.sh): the identity CA and permissions
// CA certificates, the signed governance, and for `identity` its certificate, private key and
// signed permissions: DIR/ca_cert.pem, DIR/governance.p7s, DIR/<identity>_cert.pem,
// DIR/<identity>_key.pem, DIR/permissions_<identity>.p7s.
struct SecurityConfig {
  std::filesystem::path dir;  // empty: security off
  std::string identity;       // "coordinator", "robot", "operator", ...
  // Where Debian keeps the plugins (libddsc0debian/); empty: the loader's search path.
  std::filesystem::path plugin_dir = "/usr/lib/x86_64-linux-gnu/libddsc0debian";
  bool enabled() const { return !dir.empty(); }
};

struct DdsConfig {
  std::uint32_t domain = 0;             // DDS domain id (0..232)
  std::string interface = "127.0.0.1";  // network interface address or name; default loopback
  bool multicast = false;               // SPDP/data multicast; off: unicast to `peers`
  std::vector<std::string> peers = {"127.0.0.1"};  // unicast discovery peers (addresses)
  int max_participant_index = 64;  // processes per host that find each other by unicast
  // Publisher/subscriber partition: fleets on one domain that must not see each other (tests
  // running in parallel, in-process fleets) use different partitions.
  std::string partition = "digfleet";
  SecurityConfig security;
};

// The Cyclone XML configuration for a DdsConfig (the domain element). Pure.
std::string cyclone_config_xml(const DdsConfig& config);

struct QosSpec {
  bool reliable = true;
  bool transient_local = false;     // durability: late joiners get the writer's last samples
  int history_depth = 1;            // keep-last depth; <= 0 keeps all
  double deadline_s = 0.0;          // s, expected max period between samples; 0: none
  double liveliness_lease_s = 0.0;  // s, automatic liveliness lease; 0: infinite
};

// Converts a Cyclone return code to a message ("precondition not met").
std::string dds_error_string(std::int32_t code);

class Entity {
 public:
  Entity() = default;
  explicit Entity(std::int32_t handle) : handle_(handle) {}
  ~Entity();
  Entity(Entity&& other) noexcept : handle_(other.handle_) { other.handle_ = 0; }
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  std::int32_t handle() const { return handle_; }
  bool valid() const { return handle_ > 0; }

 private:
  std::int32_t handle_ = 0;
};

class Participant {
 public:
  // Creates (or joins, within this process) the domain with the config's XML, then a participant
  // with the security properties when security is on. Errors name the file or setting.
  static Result<Participant> create(const DdsConfig& config);
  std::int32_t handle() const { return entity_.handle(); }
  std::int32_t publisher() const { return publisher_.handle(); }
  std::int32_t subscriber() const { return subscriber_.handle(); }
  const DdsConfig& config() const { return config_; }

 private:
  Participant() = default;
  std::shared_ptr<void> domain_;  // keeps the process-wide domain alive
  DdsConfig config_;
  Entity entity_;  // declared after domain_: deleted before it
  Entity publisher_;
  Entity subscriber_;
};

class Topic {
 public:
  static Result<Topic> create(const Participant& participant, const dds_topic_descriptor* type,
                              const std::string& name);
  std::int32_t handle() const { return entity_.handle(); }
  const std::string& name() const { return name_; }

 private:
  Entity entity_;
  std::string name_;
};

struct SampleInfo {
  bool valid_data = false;  // false: an instance-state change only (key fields are set)
  bool alive = true;        // false: disposed, or its writers are gone / lost liveliness
  std::int64_t source_timestamp_ns = 0;
  std::uint64_t publication_handle = 0;
};

class Writer {
 public:
  static Result<Writer> create(const Participant& participant, const Topic& topic,
                               const QosSpec& qos);
  // `sample` points at the topic's C struct.
  Status write(const void* sample);
  // Disposes the instance whose key fields `sample` holds.
  Status dispose(const void* sample);
  std::int32_t handle() const { return entity_.handle(); }
  // Matched readers right now (discovery progress).
  int matched_readers() const;

 private:
  Entity entity_;
  std::string topic_;
};

class Reader {
 public:
  static Result<Reader> create(const Participant& participant, const Topic& topic,
                               const QosSpec& qos);
  // Takes up to `max` samples (loaned, returned before this returns) and hands each to `fn`
  // with the topic's C struct. Returns how many were taken.
  Result<int> take(const std::function<void(const void* sample, const SampleInfo&)>& fn,
                   int max = 256);
  std::int32_t handle() const { return entity_.handle(); }
  // Writers matched right now.
  int matched_writers() const;

 private:
  Entity entity_;
  std::string topic_;
};

// Blocks until one of the attached readers has data or the guard is triggered.
class WaitSet {
 public:
  static Result<WaitSet> create(const Participant& participant);
  Status attach_data(const Reader& reader);  // a read condition: any unread sample
  // Returns the number of triggered conditions (0 on timeout).
  Result<int> wait(std::chrono::nanoseconds timeout);
  Status wake();  // triggers the guard condition (from another thread)

 private:
  Entity entity_;
  Entity guard_;
  std::vector<Entity> conditions_;
};

}  // namespace digfleet::fleet
