#include "digfleet/fleet/endpoints.hpp"

#include <optional>

#include "messages.hpp"

namespace digfleet::fleet {
namespace {

template <typename V>
Status lazy_write(Participant& participant, std::optional<msg::TypedWriter<V>>& writer,
                  const V& value) {
  if (!writer) {
    auto created = msg::TypedWriter<V>::create(participant);
    if (!created) return created.error();
    writer.emplace(std::move(created.value()));
  }
  return writer->write(value);
}

template <typename V>
std::vector<V> take_all(msg::TypedReader<V>& reader) {
  std::vector<V> out;
  (void)reader.take([&](const V& v, const SampleInfo& info) {
    if (info.valid_data) out.push_back(v);
  });
  return out;
}

}  // namespace

struct FleetWriter::Impl {
  Participant* participant;
  std::optional<msg::TypedWriter<FleetCommand>> commands;
  std::optional<msg::TypedWriter<RobotState>> states;
  std::optional<msg::TypedWriter<Assignment>> assignments;
  std::optional<msg::TypedWriter<TaskStatus>> statuses;
  std::optional<msg::TypedWriter<StopOrder>> stops;
};

FleetWriter::FleetWriter(Participant& participant)
    : impl_(new Impl{&participant, {}, {}, {}, {}, {}}) {}
FleetWriter::~FleetWriter() = default;
Status FleetWriter::write(const FleetCommand& v) {
  return lazy_write(*impl_->participant, impl_->commands, v);
}
Status FleetWriter::write(const RobotState& v) {
  return lazy_write(*impl_->participant, impl_->states, v);
}
Status FleetWriter::write(const Assignment& v) {
  return lazy_write(*impl_->participant, impl_->assignments, v);
}
Status FleetWriter::write(const TaskStatus& v) {
  return lazy_write(*impl_->participant, impl_->statuses, v);
}
Status FleetWriter::write(const StopOrder& v) {
  return lazy_write(*impl_->participant, impl_->stops, v);
}
int FleetWriter::command_readers() const {
  return impl_->commands ? impl_->commands->raw().matched_readers() : 0;
}

struct FleetMonitor::Impl {
  msg::TypedReader<RobotState> states;
  msg::TypedReader<TaskStatus> statuses;
  msg::TypedReader<Assignment> assignments;
  msg::TypedReader<FleetEvent> feedback;
  WaitSet waitset;
};

Result<std::unique_ptr<FleetMonitor>> FleetMonitor::create(Participant& participant) {
  auto states = msg::TypedReader<RobotState>::create(participant);
  if (!states) return states.error();
  auto statuses = msg::TypedReader<TaskStatus>::create(participant);
  if (!statuses) return statuses.error();
  auto assignments = msg::TypedReader<Assignment>::create(participant);
  if (!assignments) return assignments.error();
  auto feedback = msg::TypedReader<FleetEvent>::create(participant);
  if (!feedback) return feedback.error();
  auto waitset = WaitSet::create(participant);
  if (!waitset) return waitset.error();
  for (const Reader* r : {&states.value().raw(), &statuses.value().raw(),
                          &assignments.value().raw(), &feedback.value().raw()}) {
    if (Status s = waitset.value().attach_data(*r); !s) return s.error();
  }
  auto impl = std::unique_ptr<Impl>(new Impl{
      std::move(states.value()), std::move(statuses.value()), std::move(assignments.value()),
      std::move(feedback.value()), std::move(waitset.value())});
  return std::unique_ptr<FleetMonitor>(new FleetMonitor(std::move(impl)));
}

FleetMonitor::FleetMonitor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FleetMonitor::~FleetMonitor() = default;
std::vector<RobotState> FleetMonitor::take_states() {
  return take_all(impl_->states);
}
std::vector<TaskStatus> FleetMonitor::take_statuses() {
  return take_all(impl_->statuses);
}
std::vector<Assignment> FleetMonitor::take_assignments() {
  return take_all(impl_->assignments);
}
std::vector<FleetEvent> FleetMonitor::take_feedback() {
  return take_all(impl_->feedback);
}
void FleetMonitor::wait(double timeout_s) {
  (void)impl_->waitset.wait(std::chrono::nanoseconds(static_cast<std::int64_t>(timeout_s * 1e9)));
}

}  // namespace digfleet::fleet
