// The Cyclone DDS C API behind RAII types; every return code is converted here, once.

#include "digfleet/fleet/dds.hpp"

#include <dds/dds.h>

#include <map>
#include <mutex>

namespace digfleet::fleet {
namespace {

Error dds_failure(const std::string& what, dds_return_t code) {
  return Error{what + ": " + dds_error_string(code)};
}

std::string xml_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// One Cyclone domain per id per process, created with our XML the first time and shared by every
// participant of this process on that id.
std::mutex g_domains_mutex;
std::map<std::uint32_t, std::weak_ptr<void>> g_domains;

Result<std::shared_ptr<void>> acquire_domain(const DdsConfig& config) {
  std::lock_guard lock(g_domains_mutex);
  auto it = g_domains.find(config.domain);
  if (it != g_domains.end()) {
    if (auto alive = it->second.lock()) return alive;
  }
  const std::string xml = cyclone_config_xml(config);
  const dds_entity_t domain = dds_create_domain(config.domain, xml.c_str());
  if (domain < 0) {
    return dds_failure("dds_create_domain(" + std::to_string(config.domain) + ")", domain);
  }
  // A non-null pointer: weak_ptr::lock() on a null shared_ptr would read as expired.
  std::shared_ptr<void> owner(new dds_entity_t(domain), [](void* p) {
    auto* handle = static_cast<dds_entity_t*>(p);
    dds_delete(*handle);
    delete handle;
  });
  g_domains[config.domain] = owner;
  return owner;
}

dds_qos_t* make_qos(const QosSpec& spec) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, spec.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(
      qos, spec.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  if (spec.history_depth > 0) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, spec.history_depth);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  }
  if (spec.deadline_s > 0.0) {
    dds_qset_deadline(qos, static_cast<dds_duration_t>(spec.deadline_s * 1e9));
  }
  if (spec.liveliness_lease_s > 0.0) {
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC,
                        static_cast<dds_duration_t>(spec.liveliness_lease_s * 1e9));
  }
  return qos;
}

struct QosOwner {
  dds_qos_t* qos;
  ~QosOwner() { dds_delete_qos(qos); }
};

Status set_security(dds_qos_t* qos, const SecurityConfig& security) {
  namespace fs = std::filesystem;
  const auto file = [&](const std::string& name) { return security.dir / name; };
  const fs::path ca = file("ca_cert.pem");
  const fs::path governance = file("governance.p7s");
  const fs::path cert = file(security.identity + "_cert.pem");
  const fs::path key = file(security.identity + "_key.pem");
  const fs::path permissions = file("permissions_" + security.identity + ".p7s");
  for (const fs::path& p : {ca, governance, cert, key, permissions}) {
    if (!fs::exists(p)) {
      return Error{"--security " + security.dir.string() + ": missing " + p.string() +
                   " (run fleet/security/make-test-pki.sh)"};
    }
  }
  const auto plugin = [&](const char* name) {
    const std::string lib = std::string("libdds_security_") + name + ".so";
    return security.plugin_dir.empty() ? lib : (security.plugin_dir / lib).string();
  };
  for (const char* name : {"auth", "ac", "crypto"}) {
    if (!security.plugin_dir.empty() && !fs::exists(plugin(name))) {
      return Error{"DDS Security plugin not found: " + plugin(name)};
    }
  }
  const auto uri = [](const fs::path& p) { return "file:" + fs::absolute(p).string(); };
  dds_qset_prop(qos, "dds.sec.auth.library.path", plugin("auth").c_str());
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.crypto.library.path", plugin("crypto").c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", plugin("ac").c_str());
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", uri(ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", uri(cert).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", uri(key).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", uri(ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", uri(governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", uri(permissions).c_str());
  return Status::success();
}

}  // namespace

std::string dds_error_string(std::int32_t code) {
  return dds_strretcode(code);
}

std::string cyclone_config_xml(const DdsConfig& config) {
  std::string xml = "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>";
  if (!config.interface.empty()) {
    const bool is_address = config.interface.find_first_of(".:") != std::string::npos;
    xml += std::string("<NetworkInterface ") + (is_address ? "address" : "name") + "=\"" +
           xml_escape(config.interface) + "\"/>";
  }
  xml += "</Interfaces><AllowMulticast>";
  xml += config.multicast ? "true" : "false";
  xml += "</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>";
  xml += "<MaxAutoParticipantIndex>" + std::to_string(config.max_participant_index) +
         "</MaxAutoParticipantIndex>";
  if (!config.peers.empty()) {
    xml += "<Peers>";
    for (const std::string& peer : config.peers) {
      xml += "<Peer address=\"" + xml_escape(peer) + "\"/>";
    }
    xml += "</Peers>";
  }
  xml += "</Discovery></Domain></CycloneDDS>";
  return xml;
}

Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = other.handle_;
    other.handle_ = 0;
  }
  return *this;
}

Result<Participant> Participant::create(const DdsConfig& config) {
  if (config.domain > 232) {
    return Error{"--domain " + std::to_string(config.domain) + ": must be 0..232"};
  }
  Result<std::shared_ptr<void>> domain = acquire_domain(config);
  if (!domain) return domain.error();
  QosOwner qos{dds_create_qos()};
  if (config.security.enabled()) {
    if (Status s = set_security(qos.qos, config.security); !s) return s.error();
  }
  const dds_entity_t handle = dds_create_participant(config.domain, qos.qos, nullptr);
  if (handle < 0) {
    std::string what = "dds_create_participant(domain " + std::to_string(config.domain) + ")";
    if (config.security.enabled()) what += " with identity '" + config.security.identity + "'";
    return dds_failure(what, handle);
  }
  Participant participant;
  participant.domain_ = std::move(domain.value());
  participant.config_ = config;
  participant.entity_ = Entity(handle);
  QosOwner partition{dds_create_qos()};
  const char* name = config.partition.c_str();
  dds_qset_partition(partition.qos, 1, &name);
  const dds_entity_t publisher = dds_create_publisher(handle, partition.qos, nullptr);
  if (publisher < 0) return dds_failure("dds_create_publisher", publisher);
  participant.publisher_ = Entity(publisher);
  const dds_entity_t subscriber = dds_create_subscriber(handle, partition.qos, nullptr);
  if (subscriber < 0) return dds_failure("dds_create_subscriber", subscriber);
  participant.subscriber_ = Entity(subscriber);
  return participant;
}

Result<Topic> Topic::create(const Participant& participant, const dds_topic_descriptor* type,
                            const std::string& name) {
  const dds_entity_t handle =
      dds_create_topic(participant.handle(), type, name.c_str(), nullptr, nullptr);
  if (handle < 0) return dds_failure("dds_create_topic(" + name + ")", handle);
  Topic topic;
  topic.entity_ = Entity(handle);
  topic.name_ = name;
  return topic;
}

Result<Writer> Writer::create(const Participant& participant, const Topic& topic,
                              const QosSpec& spec) {
  QosOwner qos{make_qos(spec)};
  dds_qset_writer_data_lifecycle(qos.qos, true);
  const dds_entity_t handle =
      dds_create_writer(participant.publisher(), topic.handle(), qos.qos, nullptr);
  if (handle < 0) return dds_failure("dds_create_writer(" + topic.name() + ")", handle);
  Writer writer;
  writer.entity_ = Entity(handle);
  writer.topic_ = topic.name();
  return writer;
}

Status Writer::write(const void* sample) {
  const dds_return_t rc = dds_write(entity_.handle(), sample);
  if (rc < 0) return dds_failure("dds_write(" + topic_ + ")", rc);
  return Status::success();
}

Status Writer::dispose(const void* sample) {
  const dds_return_t rc = dds_dispose(entity_.handle(), sample);
  if (rc < 0) return dds_failure("dds_dispose(" + topic_ + ")", rc);
  return Status::success();
}

int Writer::matched_readers() const {
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(entity_.handle(), &status) < 0) return 0;
  return static_cast<int>(status.current_count);
}

Result<Reader> Reader::create(const Participant& participant, const Topic& topic,
                              const QosSpec& spec) {
  QosOwner qos{make_qos(spec)};
  const dds_entity_t handle =
      dds_create_reader(participant.subscriber(), topic.handle(), qos.qos, nullptr);
  if (handle < 0) return dds_failure("dds_create_reader(" + topic.name() + ")", handle);
  Reader reader;
  reader.entity_ = Entity(handle);
  reader.topic_ = topic.name();
  return reader;
}

Result<int> Reader::take(const std::function<void(const void*, const SampleInfo&)>& fn, int max) {
  constexpr int kBatch = 64;
  int total = 0;
  while (total < max) {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const int want = std::min(kBatch, max - total);
    const dds_return_t n = dds_take(entity_.handle(), samples, infos, static_cast<size_t>(want),
                                    static_cast<uint32_t>(want));
    if (n < 0) return dds_failure("dds_take(" + topic_ + ")", n);
    for (int i = 0; i < n; ++i) {
      SampleInfo info;
      info.valid_data = infos[i].valid_data;
      info.alive = infos[i].instance_state == DDS_IST_ALIVE;
      info.source_timestamp_ns = infos[i].source_timestamp;
      info.publication_handle = infos[i].publication_handle;
      fn(samples[i], info);
    }
    if (n > 0) dds_return_loan(entity_.handle(), samples, n);
    total += n;
    if (n < want) break;
  }
  return total;
}

int Reader::matched_writers() const {
  dds_subscription_matched_status_t status{};
  if (dds_get_subscription_matched_status(entity_.handle(), &status) < 0) return 0;
  return static_cast<int>(status.current_count);
}

Result<WaitSet> WaitSet::create(const Participant& participant) {
  const dds_entity_t ws = dds_create_waitset(participant.handle());
  if (ws < 0) return dds_failure("dds_create_waitset", ws);
  WaitSet waitset;
  waitset.entity_ = Entity(ws);
  const dds_entity_t guard = dds_create_guardcondition(participant.handle());
  if (guard < 0) return dds_failure("dds_create_guardcondition", guard);
  waitset.guard_ = Entity(guard);
  const dds_return_t rc = dds_waitset_attach(ws, guard, 0);
  if (rc < 0) return dds_failure("dds_waitset_attach(guard)", rc);
  return waitset;
}

Status WaitSet::attach_data(const Reader& reader) {
  const dds_entity_t cond = dds_create_readcondition(reader.handle(), DDS_ANY_STATE);
  if (cond < 0) return dds_failure("dds_create_readcondition", cond);
  conditions_.emplace_back(cond);
  const dds_return_t rc = dds_waitset_attach(entity_.handle(), cond, cond);
  if (rc < 0) return dds_failure("dds_waitset_attach", rc);
  return Status::success();
}

Result<int> WaitSet::wait(std::chrono::nanoseconds timeout) {
  const dds_return_t n = dds_waitset_wait(entity_.handle(), nullptr, 0, timeout.count());
  if (n < 0) return dds_failure("dds_waitset_wait", n);
  bool triggered = false;
  dds_take_guardcondition(guard_.handle(), &triggered);
  return static_cast<int>(n);
}

Status WaitSet::wake() {
  const dds_return_t rc = dds_set_guardcondition(guard_.handle(), true);
  if (rc < 0) return dds_failure("dds_set_guardcondition", rc);
  return Status::success();
}

}  // namespace digfleet::fleet
