#include "digfleet/scenarios/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <set>

#include "digfleet/core/rng.hpp"
#include "digfleet/scenarios/fusion.hpp"
#include "digfleet/scenarios/script.hpp"
#include "digfleet/sim2d/map_io.hpp"
#include "digfleet/sim2d/topdown.hpp"

namespace digfleet::scenarios {
namespace {

// After the script's last gesture the run goes on this long (the recognizer's window lags the
// gesture by up to its length) before it may end once the fleet is idle (s).
constexpr double kSettleS = 6.0;
// A robot that has seen nobody this long starts a fresh window when it sees someone again (s).
constexpr double kForgetS = 1.0;
// The synthetic performer points 0.5 rad off its facing towards the pointing arm's side
// (synth::GestureStyle::pointing_azimuth_rad's default, which sim2d's cameras draw).
constexpr double kPointingAzimuthRad = 0.5;

std::string condition_name(const Scenario& s) {
  return std::string(synth::environment_name(s.environment)) + "/" +
         std::string(synth::lighting_name(s.conditions.lighting)) + "/clutter-" +
         std::string(synth::level_name(s.conditions.clutter)) + "/degradation-" +
         std::string(synth::level_name(s.conditions.degradation));
}

struct RobotRuntime {
  sim2d::RobotId id;
  std::string name;
  std::optional<sim2d::RobotCamera> camera;
  std::unique_ptr<WindowRecognizer> recognizer;
  int next_frame = 0;
  double last_seen_s = -1e9;
  // The frames its recognizer has, moving or not; sized to the scenario's window in setup().
  MotionHistory motion{RecognizerSettings{}.window_frames};
  cv::Mat last_image;  // for the replay inset
};

struct PersonRuntime {
  std::string name;
  sim2d::PersonId id;
  interpreter::TokenSegmenter segmenter;
  interpreter::Matcher matcher;
  std::map<std::string, RobotWindow> latest;  // per robot
  std::set<std::string> contributors;  // robots fused into non-null scores since the last token
  std::vector<int> recognized;
};

class Run {
 public:
  Run(const Scenario& scenario, RunOptions options)
      : s_(scenario), options_(std::move(options)), seed_(options_.seed.value_or(scenario.seed)) {}

  Result<RunResult> execute() {
    const auto wall_start = std::chrono::steady_clock::now();
    if (Status st = setup(); !st) return st.error();
    const double dt = world_->config().time_step_s;
    double next_progress = 1.0;
    bool distance_taken = false;
    while (world_->time_s() < s_.duration_s - 1e-9) {
      const double t = world_->time_s();
      if (!distance_taken && (script_.gestures.empty() || t >= script_.gestures.front().start_s)) {
        take_distance();
        distance_taken = true;
      }
      for (PersonRuntime& p : people_) fleet_->update_user(p.name, world_->person(p.id)->pose);
      if (Status st = cameras(t); !st) return st.error();
      for (PersonRuntime& p : people_) {
        // A gesture under way holds the sequence's timeout clock at its start, as
        // Matcher::push judges a token by its start.
        const double clock = std::min(t, p.segmenter.open_since_s().value_or(t));
        handle(p, p.matcher.tick(clock), t);
      }
      fleet_->update(t, dt);
      drain_fleet_events();
      world_->step();
      if (Status st = replay(t); !st) return st.error();
      if (options_.progress && t >= next_progress) {
        options_.progress(t);
        next_progress += 1.0;
      }
      if (finished(world_->time_s())) break;
    }
    if (!distance_taken) take_distance();
    const double t_end = world_->time_s();
    for (PersonRuntime& p : people_) {
      for (const interpreter::GestureToken& token : p.segmenter.finish())
        emit_token(p, token, t_end);
    }
    drain_fleet_events();
    for (const sim2d::CollisionEvent& c : world_->collisions()) {
      timeline({c.time_s, "collision", "", world_->robot(c.robot)->name, c.other});
    }
    if (recorder_) recorder_->close();
    result_.summary.wall_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    return finish(t_end);
  }

 private:
  Status setup() {
    Result<std::shared_ptr<const interpreter::CompiledGrammar>> grammar =
        interpreter::load_compiled_grammar(s_.grammar_file);
    if (!grammar) return Error{"grammar: " + grammar.error().message};
    grammar_ = grammar.value();
    for (const std::optional<int> g : {grammar_->grammar().stop, grammar_->grammar().cancel}) {
      if (g) halting_.push_back(*g);
    }
    Result<ResolvedScript> script = resolve_script(s_, *grammar_, seed_);
    if (!script) return script.error();
    script_ = std::move(script.value());
    Result<sim2d::World> world = sim2d::World::create(s_.map);
    if (!world) return Error{s_.file.string() + ": map: " + world.error().message};
    world_.emplace(std::move(world.value()));
    const std::string file = s_.file.string();
    for (const RobotSpec& r : s_.robots) {
      Result<sim2d::RobotId> id = world_->add_robot(r.name, r.pose, r.body);
      if (!id)
        return Error{file + ":" + std::to_string(r.line) + ": robots: " + id.error().message};
      RobotRuntime rt;
      rt.id = id.value();
      rt.motion = MotionHistory(s_.recognizer.window_frames);
      rt.name = r.name;
      if (r.has_camera) {
        sim2d::RobotCameraConfig c = r.camera;
        c.environment = s_.environment;
        c.conditions = s_.conditions;
        c.seed = derive_seed(seed_, robots_.size() + 1);
        rt.camera.emplace(rt.id, c);
        fps_ = c.fps;
      }
      robots_.push_back(std::move(rt));
    }
    for (std::size_t i = 0; i < s_.people.size(); ++i) {
      const PersonSpec& p = s_.people[i];
      sim2d::PersonSpec spec;
      spec.name = p.name;
      spec.start = p.pose;
      if (p.place) {
        const RobotSpec* robot = nullptr;
        for (const RobotSpec& r : s_.robots) {
          if (r.name == p.place->robot) robot = &r;
        }
        Rng rng(derive_seed(seed_, 0x9E0 + i));
        const double d = rng.uniform(p.place->min_distance_m, p.place->max_distance_m);
        spec.start = {robot->pose.x + d * std::cos(robot->pose.yaw),
                      robot->pose.y + d * std::sin(robot->pose.yaw), robot->pose.yaw + M_PI};
        const Status st =
            sim2d::check_placement(s_.map, {spec.start.x, spec.start.y}, p.radius,
                                   "person '" + p.name + "' placed " + std::to_string(d) +
                                       " m from '" + robot->name + "'");
        if (!st)
          return Error{file + ":" + std::to_string(p.line) +
                       ": people.place: " + st.error().message};
      }
      spec.route = p.route;
      spec.loop = p.loop;
      spec.radius = p.radius;
      spec.performer_id = p.performer_id;
      if (const auto it = script_.cues.find(p.name); it != script_.cues.end())
        spec.gestures = it->second;
      Result<sim2d::PersonId> id = world_->add_person(spec);
      if (!id)
        return Error{file + ":" + std::to_string(p.line) + ": people: " + id.error().message};
      interpreter::SegmenterConfig seg = s_.segmenter;
      seg.window_period_s = s_.recognizer.stride / fps_;
      people_.push_back({p.name,
                         id.value(),
                         interpreter::TokenSegmenter(seg),
                         interpreter::Matcher(grammar_),
                         {},
                         {},
                         {}});
    }
    const unsigned planner_seed = static_cast<unsigned>(seed_ & 0x7fffffff);
    Result<std::unique_ptr<FleetDriver>> driver = Error{};
    if (options_.fleet_kind.value_or(s_.fleet) == FleetKind::kDirect) {
      DirectFleetConfig fleet = options_.fleet;
      fleet.seed = planner_seed;
      driver = make_direct_fleet(*world_, fleet);
    } else {
      DdsFleetConfig fleet = options_.dds_fleet;
      fleet.seed = planner_seed;
      driver = make_dds_fleet(*world_, fleet);
    }
    if (!driver) return Error{"fleet: " + driver.error().message};
    fleet_ = std::move(driver.value());
    if (!options_.recognizers) {
      Result<RecognizerFactory> factory = make_dignet_recognizers(s_);
      if (!factory) return factory.error();
      options_.recognizers = std::move(factory.value());
    }
    if (options_.replay) {
      Result<sim2d::TopDownRecorder> recorder =
          sim2d::TopDownRecorder::open(*options_.replay, options_.replay_fps);
      if (!recorder) return Error{"--replay: " + recorder.error().message};
      recorder_.emplace(std::move(recorder.value()));
    }
    for (const TimedGesture& g : script_.gestures) {
      timeline(
          {g.start_s, "script", g.person, "", std::string(interpreter::gesture_name(g.gesture))});
    }
    return Status::success();
  }

  void timeline(TimelineEntry e) { result_.timeline.push_back(std::move(e)); }

  void take_distance() {
    const std::string user = script_.gestures.empty()
                                 ? (people_.empty() ? std::string() : people_.front().name)
                                 : script_.gestures.front().person;
    double best = 0.0;
    bool any = false;
    for (const PersonRuntime& p : people_) {
      if (p.name != user) continue;
      const Pose2D u = world_->person(p.id)->pose;
      for (const RobotRuntime& r : robots_) {
        const Pose2D q = world_->robot(r.id)->pose;
        const double d = std::hypot(q.x - u.x, q.y - u.y);
        if (!any || d < best) best = d;
        any = true;
      }
    }
    result_.summary.distance_m = best;
  }

  // Each robot camera at its frame times: robots that see somebody render and recognize.
  Status cameras(double t) {
    for (RobotRuntime& r : robots_) {
      if (!r.camera) continue;
      const double fps = r.camera->config().fps;
      if (t + 1e-9 < r.next_frame / fps) continue;
      r.next_frame = static_cast<int>(std::floor(t * fps + 1e-9)) + 1;
      const bool live = options_.live && options_.live->robot == r.name;
      Result<std::vector<sim2d::PersonObservation>> seen =
          sim2d::observe_people(*world_, r.id, r.camera->config());
      if (!seen) return seen.error();
      std::vector<sim2d::PersonObservation> visible;
      for (const auto& o : seen.value()) {
        if (o.visible()) visible.push_back(o);
      }
      if (live && visible.empty() && !seen.value().empty()) visible.push_back(seen.value().front());
      if (visible.empty()) {
        if (t - r.last_seen_s > kForgetS) {
          r.recognizer.reset();
          r.motion.clear();
        }
        continue;
      }
      sim2d::CameraFrame frame;
      if (live) {
        Result<std::optional<perception::Frame>> next = options_.live->source->next();
        if (!next) return Error{"--camera: " + next.error().message};
        if (!next.value()) return Error{"--camera: the camera stream ended"};
        frame.image = next.value()->image;
        frame.time_s = t;
        frame.observations = visible;
      } else if (!options_.render_pixels) {
        frame.time_s = t;
        frame.observations = seen.value();
      } else {
        Result<sim2d::CameraFrame> rendered = r.camera->render_now(*world_);
        if (!rendered) return rendered.error();
        frame = std::move(rendered.value());
      }
      ++result_.frames_rendered;
      r.last_seen_s = t;
      if (options_.replay) r.last_image = frame.image;
      if (!r.recognizer) {
        Result<std::unique_ptr<WindowRecognizer>> made = options_.recognizers(r.name);
        if (!made) return made.error();
        r.recognizer = std::move(made.value());
      }
      Result<sim2d::RobotState> odometry = world_->robot(r.id);
      if (!odometry) return odometry.error();
      r.motion.push(camera_moving(odometry->speed, odometry->turn_rate, s_.moving_camera));
      const std::optional<perception::WindowScores> w = r.recognizer->push(frame, *world_);
      if (!w) continue;
      ++result_.windows;
      // The window belongs to the visible person whose distance best matches the recognizer's
      // estimate (the nearest one when it found nobody).
      const sim2d::PersonObservation* who = &visible.front();
      for (const auto& o : visible) {
        const double target = w->person_found && w->distance_m > 0 ? w->distance_m : 0.0;
        if (std::abs(o.distance_m - target) < std::abs(who->distance_m - target)) who = &o;
      }
      RobotWindow rw;
      rw.robot = r.name;
      rw.time_s = t;
      for (std::size_t c = 0; c < rw.probabilities.size(); ++c)
        rw.probabilities[c] = w->probabilities[c];
      rw.confidence = w->confidence;
      if (const std::optional<GestureProbabilities> gated = gate_moving_window(
              rw.probabilities, r.motion.moving_fraction(), halting_, s_.moving_camera)) {
        rw.probabilities = *gated;
        rw.confidence = *std::max_element(rw.probabilities.begin(), rw.probabilities.end());
        ++result_.moving_windows;
      }
      rw.distance_m = w->person_found && w->distance_m > 0 ? w->distance_m : who->distance_m;
      for (PersonRuntime& p : people_) {
        if (p.id == who->person) {
          p.latest[r.name] = rw;
          fresh_.insert(p.name);
        }
      }
    }
    for (PersonRuntime& p : people_) {
      if (!fresh_.contains(p.name)) continue;
      std::vector<RobotWindow> windows;
      for (const auto& [robot, w] : p.latest) windows.push_back(w);
      const FusedScores fused = fuse_windows(windows, t, s_.fusion);
      const auto& pr = fused.scores.probabilities;
      if (std::max_element(pr.begin(), pr.end()) - pr.begin() != interpreter::kNullGesture) {
        p.contributors.insert(fused.contributors.begin(), fused.contributors.end());
      }
      for (const interpreter::GestureToken& token : p.segmenter.push(fused.scores))
        emit_token(p, token, t);
    }
    fresh_.clear();
    return Status::success();
  }

  void emit_token(PersonRuntime& p, const interpreter::GestureToken& token, double t) {
    RecognizedToken rt;
    rt.person = p.name;
    rt.gesture = token.gesture;
    rt.start_s = token.start_s;
    rt.end_s = token.end_s;
    rt.confidence = token.confidence;
    rt.robots.assign(p.contributors.begin(), p.contributors.end());
    p.contributors.clear();
    p.recognized.push_back(token.gesture);
    std::string robots;
    for (const auto& r : rt.robots) robots += (robots.empty() ? "" : ",") + r;
    timeline({t, "token", p.name, robots, std::string(interpreter::gesture_name(token.gesture))});
    result_.tokens.push_back(rt);
    handle(p, p.matcher.push(token), t);
  }

  void handle(PersonRuntime& p, const interpreter::Matcher::Output& out, double t) {
    for (const interpreter::FeedbackEvent& e : out.events) {
      timeline({e.time_s, "feedback", p.name, "",
                std::string(interpreter::event_kind_name(e.kind)) + ": " + e.message});
    }
    for (const interpreter::Command& c : out.commands) {
      FleetRequest request;
      request.command = c;
      request.user = p.name;
      request.user_pose = world_->person(p.id)->pose;
      const auto person = world_->person(p.id);
      const synth::PerformerTraits traits = synth::performer_traits(person->performer_id);
      request.pointing_yaw =
          request.user_pose.yaw +
          (traits.dominant_arm == synth::Side::kLeft ? kPointingAzimuthRad : -kPointingAzimuthRad);
      IssuedCommand issued;
      issued.time_s = t;
      issued.action = c.action;
      issued.rule = c.rule;
      issued.target = interpreter::target_string(c.target);
      issued.user = p.name;
      issued.robots = fleet_->submit(request, t);
      std::string robots;
      for (const auto& r : issued.robots) robots += (robots.empty() ? "" : ",") + r;
      timeline(
          {t, "command", p.name, robots, c.action + " (" + c.rule + ", " + issued.target + ")"});
      result_.commands.push_back(std::move(issued));
    }
  }

  void drain_fleet_events() {
    for (const FleetLogEvent& e : fleet_->take_events()) {
      timeline({e.time_s, "fleet", "", e.robot, e.kind + ": " + e.message});
    }
  }

  bool finished(double t) const {
    if (s_.end_after_script_s) return t >= script_.end_s + *s_.end_after_script_s;
    if (t < script_.end_s + kSettleS || fleet_->busy()) return false;
    return std::all_of(people_.begin(), people_.end(), [](const PersonRuntime& p) {
      return p.matcher.state() != interpreter::Matcher::State::kPending;
    });
  }

  Status replay(double t) {
    if (!recorder_ || t + 1e-9 < next_replay_s_) return Status::success();
    next_replay_s_ += 1.0 / options_.replay_fps;
    sim2d::TopDownOverlay overlay;
    for (const RobotSnapshot& r : fleet_->robots()) {
      if (r.status == "moving" && !r.path.empty()) overlay.paths.push_back(r.path);
      if (r.has_goal) overlay.goals.emplace_back(r.name, r.goal);
    }
    for (const RecognizedToken& token : result_.tokens) {
      overlay.tokens.push_back(std::string(interpreter::gesture_name(token.gesture)));
    }
    if (overlay.tokens.size() > 8)
      overlay.tokens.erase(overlay.tokens.begin(), overlay.tokens.end() - 8);
    char caption[160];
    std::snprintf(caption, sizeof caption, "%s  t = %.1f s  commands: %zu", s_.name.c_str(), t,
                  result_.commands.size());
    overlay.caption = caption;
    for (const RobotRuntime& r : robots_) {
      if (r.last_image.empty() ||
          (!options_.replay_camera.empty() && r.name != options_.replay_camera))
        continue;
      if (t - r.last_seen_s > kForgetS) continue;
      overlay.inset = r.last_image;
      overlay.inset_label = r.name + " camera";
      break;
    }
    cv::Mat frame = sim2d::render_topdown(*world_, overlay);
    if (replay_size_.empty()) replay_size_ = frame.size();
    if (frame.size() != replay_size_) cv::resize(frame, frame, replay_size_);
    return recorder_->write(frame);
  }

  Result<RunResult> finish(double t_end) {
    RunSummary& sum = result_.summary;
    sum.scenario = s_.name;
    sum.seed = seed_;
    sum.expected_tokens = s_.expect.tokens ? *s_.expect.tokens : script_.expected_tokens;
    for (const PersonRuntime& p : people_) {
      sum.recognized_tokens.insert(sum.recognized_tokens.end(), p.recognized.begin(),
                                   p.recognized.end());
    }
    sum.sequence_correct = sequence_correct(sum.expected_tokens, sum.recognized_tokens);
    const bool check_commands =
        s_.expect.commands.has_value() || !script_.generated_commands.empty();
    result_.expected_commands =
        s_.expect.commands ? *s_.expect.commands : script_.generated_commands;
    const CommandMatch match = match_commands(result_.expected_commands, result_.commands);
    sum.expected_commands = match.expected;
    sum.matched_commands = match.matched;
    sum.false_commands = match.false_commands;
    if (match.expected > 0 && match.matched == match.expected) {
      // The time of the command that completed the expected list.
      int seen = 0;
      for (const IssuedCommand& c : result_.commands) {
        const CommandMatch partial =
            match_commands(result_.expected_commands,
                           {result_.commands.begin(), result_.commands.begin() + (++seen)});
        if (partial.matched == match.expected) {
          sum.completion_time_s = c.time_s;
          break;
        }
      }
    }
    for (const RobotSnapshot& r : fleet_->robots())
      result_.robots.push_back({r.name, r.pose, r.status});
    sum.collisions = static_cast<int>(world_->collisions().size());
    sum.sim_time_s = t_end;
    double gesturing = 0.0;
    for (const TimedGesture& g : script_.gestures) gesturing += g.end_s - g.start_s;
    sum.null_time_s = std::max(0.0, t_end - gesturing);
    sum.condition = condition_name(s_);
    result_.goals_reached = fleet_->goals_reached();
    result_.world_hash = world_->hash();
    RunFacts facts;
    facts.expected_tokens = sum.expected_tokens;
    facts.recognized_tokens = sum.recognized_tokens;
    facts.expected_commands = result_.expected_commands;
    facts.check_commands = check_commands;
    facts.commands = result_.commands;
    facts.robots = result_.robots;
    facts.collisions = sum.collisions;
    facts.sim_time_s = t_end;
    result_.failed_checks = check_outcome(s_.expect, facts);
    sum.success = result_.failed_checks.empty();
    std::stable_sort(
        result_.timeline.begin(), result_.timeline.end(),
        [](const TimelineEntry& a, const TimelineEntry& b) { return a.time_s < b.time_s; });
    return std::move(result_);
  }

  const Scenario& s_;
  RunOptions options_;
  std::uint64_t seed_;
  std::shared_ptr<const interpreter::CompiledGrammar> grammar_;
  std::vector<int> halting_;  // the grammar's stop and cancel gestures (moving_camera.hpp)
  ResolvedScript script_;
  std::optional<sim2d::World> world_;
  std::unique_ptr<FleetDriver> fleet_;
  std::vector<RobotRuntime> robots_;
  std::vector<PersonRuntime> people_;
  std::set<std::string> fresh_;
  double fps_ = 21.0;
  std::optional<sim2d::TopDownRecorder> recorder_;
  double next_replay_s_ = 0.0;
  cv::Size replay_size_;
  RunResult result_;
};

}  // namespace

Result<RunResult> run_scenario(const Scenario& scenario, RunOptions options) {
  Run run(scenario, std::move(options));
  return run.execute();
}

}  // namespace digfleet::scenarios
