#include "messages.hpp"

namespace digfleet::fleet::msg {
namespace {

std::string str(const char* s) {
  return s ? std::string(s) : std::string();
}
char* borrow(const std::string& s) {
  return const_cast<char*>(s.c_str());
}

Pose2D from_c(const digfleet_msg_dds__Pose2D_& p) {
  return {p.x, p.y, p.yaw};
}
digfleet_msg_dds__Pose2D_ to_c(const Pose2D& p) {
  return {p.x, p.y, p.yaw};
}

Status write_c(Writer& writer, const void* sample) {
  return writer.write(sample);
}

}  // namespace

RobotState from_c(const digfleet_msg_dds__RobotState_& c) {
  RobotState v;
  v.robot_id = str(c.robot_id);
  v.seq = c.seq;
  v.stamp_s = c.stamp_s;
  v.pose = from_c(c.pose);
  v.speed = c.speed;
  v.turn_rate = c.turn_rate;
  v.battery = c.battery;
  v.task_id = str(c.task_id);
  v.assignment_seq = c.assignment_seq;
  v.task_state = static_cast<TaskState>(c.task_state);
  v.health = static_cast<Health>(c.health);
  v.footprint_radius = c.footprint_radius;
  v.max_speed = c.max_speed;
  v.goal = from_c(c.goal);
  v.action = str(c.action);
  return v;
}

Status write(Writer& writer, const RobotState& v) {
  digfleet_msg_dds__RobotState_ c{};
  c.robot_id = borrow(v.robot_id);
  c.seq = v.seq;
  c.stamp_s = v.stamp_s;
  c.pose = to_c(v.pose);
  c.speed = v.speed;
  c.turn_rate = v.turn_rate;
  c.battery = v.battery;
  c.task_id = borrow(v.task_id);
  c.assignment_seq = v.assignment_seq;
  c.task_state = static_cast<uint8_t>(v.task_state);
  c.health = static_cast<uint8_t>(v.health);
  c.footprint_radius = v.footprint_radius;
  c.max_speed = v.max_speed;
  c.goal = to_c(v.goal);
  c.action = borrow(v.action);
  return write_c(writer, &c);
}

FleetCommand from_c(const digfleet_msg_dds__Command_& c) {
  FleetCommand v;
  v.source_user = str(c.source_user);
  v.seq = c.seq;
  v.command.action = str(c.action);
  v.command.rule = str(c.rule);
  v.command.target.kind = static_cast<interpreter::TargetKind>(c.target_kind);
  v.command.target.name = str(c.target_name);
  for (uint32_t i = 0; i < c.parameters._length; ++i) {
    const digfleet_msg_dds__Parameter_& p = c.parameters._buffer[i];
    interpreter::Parameter param;
    param.name = str(p.name);
    param.value.is_number = p.is_number;
    param.value.number = p.number;
    param.value.unit = str(p.unit);
    param.value.text = str(p.text);
    v.command.parameters.push_back(std::move(param));
  }
  v.command.scale = c.scale;
  for (uint32_t i = 0; i < c.gestures._length; ++i)
    v.command.gestures.push_back(c.gestures._buffer[i]);
  v.command.time_s = c.time_s;
  v.command.confidence = c.confidence;
  v.user = from_c(c.user);
  v.pointing_yaw = c.pointing_yaw;
  return v;
}

Status write(Writer& writer, const FleetCommand& v) {
  std::vector<digfleet_msg_dds__Parameter_> params;
  for (const interpreter::Parameter& p : v.command.parameters) {
    params.push_back({borrow(p.name), p.value.is_number, p.value.number, borrow(p.value.unit),
                      borrow(p.value.text)});
  }
  std::vector<int32_t> gestures(v.command.gestures.begin(), v.command.gestures.end());
  digfleet_msg_dds__Command_ c{};
  c.source_user = borrow(v.source_user);
  c.seq = v.seq;
  c.action = borrow(v.command.action);
  c.rule = borrow(v.command.rule);
  c.target_kind = static_cast<uint8_t>(v.command.target.kind);
  c.target_name = borrow(v.command.target.name);
  c.parameters._length = c.parameters._maximum = static_cast<uint32_t>(params.size());
  c.parameters._buffer = params.data();
  c.parameters._release = false;
  c.scale = v.command.scale;
  c.gestures._length = c.gestures._maximum = static_cast<uint32_t>(gestures.size());
  c.gestures._buffer = gestures.data();
  c.gestures._release = false;
  c.time_s = v.command.time_s;
  c.confidence = v.command.confidence;
  c.user = to_c(v.user);
  c.pointing_yaw = v.pointing_yaw;
  return write_c(writer, &c);
}

Assignment from_c(const digfleet_msg_dds__Assignment_& c) {
  Assignment v;
  v.robot_id = str(c.robot_id);
  v.seq = c.seq;
  v.task_id = str(c.task_id);
  v.action = str(c.action);
  v.goal = from_c(c.goal);
  v.path.robot_id = str(c.path.robot_id);
  for (uint32_t i = 0; i < c.path.points._length; ++i) {
    const digfleet_msg_dds__PathPoint_& p = c.path.points._buffer[i];
    v.path.points.push_back({from_c(p.pose), p.time_s, p.speed});
  }
  v.start_delay_s = c.start_delay_s;
  return v;
}

Status write(Writer& writer, const Assignment& v) {
  std::vector<digfleet_msg_dds__PathPoint_> points;
  points.reserve(v.path.points.size());
  for (const PathPoint& p : v.path.points) points.push_back({to_c(p.pose), p.time_s, p.speed});
  digfleet_msg_dds__Assignment_ c{};
  c.robot_id = borrow(v.robot_id);
  c.seq = v.seq;
  c.task_id = borrow(v.task_id);
  c.action = borrow(v.action);
  c.goal = to_c(v.goal);
  c.path.robot_id = borrow(v.path.robot_id);
  c.path.points._length = c.path.points._maximum = static_cast<uint32_t>(points.size());
  c.path.points._buffer = points.data();
  c.path.points._release = false;
  c.start_delay_s = v.start_delay_s;
  return write_c(writer, &c);
}

StopOrder from_c(const digfleet_msg_dds__Stop_& c) {
  return {str(c.robot_id), c.seq, str(c.reason)};
}

Status write(Writer& writer, const StopOrder& v) {
  digfleet_msg_dds__Stop_ c{borrow(v.robot_id), v.seq, borrow(v.reason)};
  return write_c(writer, &c);
}

TaskStatus from_c(const digfleet_msg_dds__TaskStatus_& c) {
  TaskStatus v;
  v.robot_id = str(c.robot_id);
  v.seq = c.seq;
  v.task_id = str(c.task_id);
  v.assignment_seq = c.assignment_seq;
  v.state = static_cast<TaskState>(c.state);
  v.progress = c.progress;
  v.message = str(c.message);
  v.stamp_s = c.stamp_s;
  return v;
}

Status write(Writer& writer, const TaskStatus& v) {
  digfleet_msg_dds__TaskStatus_ c{};
  c.robot_id = borrow(v.robot_id);
  c.seq = v.seq;
  c.task_id = borrow(v.task_id);
  c.assignment_seq = v.assignment_seq;
  c.state = static_cast<uint8_t>(v.state);
  c.progress = v.progress;
  c.message = borrow(v.message);
  c.stamp_s = v.stamp_s;
  return write_c(writer, &c);
}

Heartbeat from_c(const digfleet_msg_dds__Heartbeat_& c) {
  return {str(c.robot_id), c.seq, c.stamp_s};
}

Status write(Writer& writer, const Heartbeat& v) {
  digfleet_msg_dds__Heartbeat_ c{borrow(v.robot_id), v.seq, v.stamp_s};
  return write_c(writer, &c);
}

FleetEvent from_c(const digfleet_msg_dds__Feedback_& c) {
  FleetEvent v;
  v.robot_id = str(c.robot_id);
  v.task_id = str(c.task_id);
  v.kind = static_cast<FleetEvent::Kind>(c.kind);
  v.message = str(c.message);
  v.time_s = c.stamp_s;
  return v;
}

Status write(Writer& writer, const FleetEvent& v) {
  digfleet_msg_dds__Feedback_ c{};
  c.robot_id = borrow(v.robot_id);
  c.task_id = borrow(v.task_id);
  c.kind = static_cast<uint8_t>(v.kind);
  c.message = borrow(v.message);
  c.stamp_s = v.time_s;
  return write_c(writer, &c);
}

}  // namespace digfleet::fleet::msg
