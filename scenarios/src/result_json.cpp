// The JSON forms of a run and of a batch (DESIGN.md's keys for `digfleet run` and
// `digfleet evaluate`, plus details).

#include <nlohmann/json.hpp>

#include "digfleet/interpreter/vocabulary.hpp"
#include "digfleet/scenarios/runner.hpp"

namespace digfleet::scenarios {
namespace {

using nlohmann::json;

json token_names(const std::vector<int>& tokens) {
  json out = json::array();
  for (int t : tokens) out.push_back(std::string(interpreter::gesture_name(t)));
  return out;
}

std::vector<int> token_ids(const json& names, const std::string& source, const char* key) {
  std::vector<int> out;
  for (const auto& n : names) {
    const auto id = interpreter::gesture_id(n.get<std::string>());
    if (!id)
      throw std::runtime_error(source + ": " + key + ": unknown gesture '" + n.get<std::string>() +
                               "'");
    out.push_back(*id);
  }
  return out;
}

json pose_json(const Pose2D& p) {
  return json::array({p.x, p.y, p.yaw});
}

}  // namespace

std::string result_to_json(const RunResult& r, bool include_wall_time) {
  const RunSummary& s = r.summary;
  json j;
  j["scenario"] = s.scenario;
  j["seed"] = s.seed;
  j["expected_tokens"] = token_names(s.expected_tokens);
  j["recognized_tokens"] = token_names(s.recognized_tokens);
  j["sequence_correct"] = s.sequence_correct;
  j["token_accuracy"] = token_accuracy(align_tokens(s.expected_tokens, s.recognized_tokens));
  json commands = json::array();
  for (const IssuedCommand& c : r.commands) {
    commands.push_back({{"time_s", c.time_s},
                        {"action", c.action},
                        {"rule", c.rule},
                        {"target", c.target},
                        {"robots", c.robots},
                        {"user", c.user}});
  }
  j["commands"] = commands;
  json expected = json::array();
  for (const ExpectedCommand& c : r.expected_commands) {
    expected.push_back({{"action", c.action}, {"robot", c.robot}});
  }
  j["expected_commands"] = expected;
  j["expected_command_count"] = s.expected_commands;
  j["matched_commands"] = s.matched_commands;
  j["false_commands"] = s.false_commands;
  j["goals_reached"] = r.goals_reached;
  j["collisions"] = s.collisions;
  j["sim_time_s"] = s.sim_time_s;
  j["completion_time_s"] = s.completion_time_s ? json(*s.completion_time_s) : json(nullptr);
  j["null_time_s"] = s.null_time_s;
  j["distance_m"] = s.distance_m;
  j["condition"] = s.condition;
  j["success"] = s.success;
  j["failed_checks"] = r.failed_checks;
  json tokens = json::array();
  for (const RecognizedToken& t : r.tokens) {
    tokens.push_back({{"person", t.person},
                      {"label", std::string(interpreter::gesture_name(t.gesture))},
                      {"start", t.start_s},
                      {"end", t.end_s},
                      {"confidence", t.confidence},
                      {"robots", t.robots}});
  }
  j["tokens"] = tokens;
  json robots = json::array();
  for (const FinalRobot& f : r.robots) {
    robots.push_back({{"name", f.name}, {"pose", pose_json(f.pose)}, {"status", f.status}});
  }
  j["robots"] = robots;
  j["windows"] = r.windows;
  j["moving_windows"] = r.moving_windows;
  j["frames_rendered"] = r.frames_rendered;
  j["world_hash"] = std::to_string(r.world_hash);
  json timeline = json::array();
  for (const TimelineEntry& e : r.timeline) {
    json item = {{"t", e.time_s}, {"kind", e.kind}, {"text", e.text}};
    if (!e.person.empty()) item["person"] = e.person;
    if (!e.robot.empty()) item["robot"] = e.robot;
    timeline.push_back(item);
  }
  j["timeline"] = timeline;
  if (include_wall_time) {
    j["wall_time_s"] = s.wall_time_s;
    j["wall_time_per_sim_minute_s"] = s.sim_time_s > 0 ? s.wall_time_s / (s.sim_time_s / 60) : 0.0;
  }
  return j.dump(2);
}

Result<RunSummary> summary_from_json(const std::string& text, const std::string& source) {
  try {
    const json j = json::parse(text);
    RunSummary s;
    s.scenario = j.at("scenario").get<std::string>();
    s.seed = j.at("seed").get<std::uint64_t>();
    s.expected_tokens = token_ids(j.at("expected_tokens"), source, "expected_tokens");
    s.recognized_tokens = token_ids(j.at("recognized_tokens"), source, "recognized_tokens");
    s.sequence_correct = j.at("sequence_correct").get<bool>();
    s.expected_commands = j.at("expected_command_count").get<int>();
    s.matched_commands = j.at("matched_commands").get<int>();
    s.false_commands = j.at("false_commands").get<int>();
    s.collisions = j.at("collisions").get<int>();
    s.sim_time_s = j.at("sim_time_s").get<double>();
    if (!j.at("completion_time_s").is_null())
      s.completion_time_s = j.at("completion_time_s").get<double>();
    s.null_time_s = j.at("null_time_s").get<double>();
    s.distance_m = j.at("distance_m").get<double>();
    s.condition = j.at("condition").get<std::string>();
    s.success = j.at("success").get<bool>();
    s.wall_time_s = j.value("wall_time_s", 0.0);
    return s;
  } catch (const std::exception& e) {
    return Error{source + ": " + e.what()};
  }
}

std::string token_breakdown_json(const Evaluation& e) {
  json bands = json::array();
  for (const BandStats& b : e.by_distance) {
    bands.push_back({{"min", b.min_m},
                     {"max", b.max_m},
                     {"sequences", b.sequences},
                     {"sequence_accuracy", b.sequence_accuracy},
                     {"token_accuracy", b.token_accuracy}});
  }
  json conditions = json::array();
  for (const ConditionStats& c : e.by_condition) {
    conditions.push_back({{"condition", c.condition},
                          {"sequences", c.sequences},
                          {"sequence_accuracy", c.sequence_accuracy},
                          {"token_accuracy", c.token_accuracy}});
  }
  json inserted = json::object(), deleted = json::object();
  for (int c = 0; c < interpreter::kGestureCount; ++c) {
    const std::string name(interpreter::gesture_name(c));
    if (const int n = e.insertions_by_class[static_cast<std::size_t>(c)]; n > 0) inserted[name] = n;
    if (const int n = e.deletions_by_class[static_cast<std::size_t>(c)]; n > 0) deleted[name] = n;
  }
  const json out = {{"by_distance", bands},
                    {"by_condition", conditions},
                    {"confusion", e.confusion},
                    {"token_errors",
                     {{"substitutions", e.substitutions},
                      {"deletions", e.deletions},
                      {"insertions", e.insertions},
                      {"insertions_by_class", inserted},
                      {"deletions_by_class", deleted}}}};
  return out.dump();
}

std::string evaluation_to_json(const Evaluation& e, const std::vector<RunSummary>& runs) {
  json j;
  j["runs"] = e.runs;
  j["sequences"] = e.sequences;
  j["sequence_accuracy"] = e.sequence_accuracy;
  j["token_accuracy"] = e.token_accuracy;
  j["command_success_rate"] = e.command_success_rate;
  j["collisions"] = e.collisions;
  j["false_commands"] = e.false_commands;
  j["false_commands_per_hour"] = e.false_commands_per_hour;
  j["mean_completion_time_s"] = e.mean_completion_time_s;
  j["successes"] = e.successes;
  j["wall_time_per_sim_minute_s"] = e.wall_time_per_sim_minute_s;
  j.update(json::parse(token_breakdown_json(e)));
  json list = json::array();
  for (const RunSummary& r : runs) {
    list.push_back({{"scenario", r.scenario},
                    {"seed", r.seed},
                    {"expected_tokens", token_names(r.expected_tokens)},
                    {"recognized_tokens", token_names(r.recognized_tokens)},
                    {"sequence_correct", r.sequence_correct},
                    {"success", r.success},
                    {"distance_m", r.distance_m},
                    {"false_commands", r.false_commands},
                    {"collisions", r.collisions},
                    {"sim_time_s", r.sim_time_s}});
  }
  j["run_list"] = list;
  return j.dump(2);
}

}  // namespace digfleet::scenarios
