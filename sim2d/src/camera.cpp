#include "digfleet/sim2d/camera.hpp"

#include <cmath>
#include <map>
#include <tuple>

#include "digfleet/synth/motion.hpp"

namespace digfleet::sim2d {
namespace {

double wrap_angle(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

// A motion whose clock starts at `start_s` of the renderer's clock: each person's gesture
// begins when its cue does, whatever the camera's frame time.
class ShiftedMotion final : public synth::Motion {
 public:
  ShiftedMotion(std::shared_ptr<const synth::Motion> inner, double start_s)
      : inner_(std::move(inner)), start_s_(start_s) {}
  synth::ActorPose at(double t_s) const override { return inner_->at(t_s - start_s_); }

 private:
  std::shared_ptr<const synth::Motion> inner_;
  double start_s_;
};

}  // namespace

PersonObservation observe_geometry(const Pose2D& camera_pose, const Pose2D& person_pose,
                                   double horizontal_fov_deg, double max_range_m) {
  PersonObservation o;
  const double dx = person_pose.x - camera_pose.x, dy = person_pose.y - camera_pose.y;
  o.distance_m = std::hypot(dx, dy);
  o.bearing_rad = wrap_angle(std::atan2(dy, dx) - camera_pose.yaw);
  // 0 when the person faces the camera: the facing against the direction person -> camera.
  o.relative_facing_rad = wrap_angle(person_pose.yaw - std::atan2(-dy, -dx));
  const double half_fov = 0.5 * horizontal_fov_deg * M_PI / 180.0;
  o.in_field_of_view =
      o.distance_m > 0.2 && o.distance_m <= max_range_m && std::abs(o.bearing_rad) <= half_fov;
  return o;
}

Result<std::vector<PersonObservation>> observe_people(const World& world, RobotId robot,
                                                      const RobotCameraConfig& config) {
  const Result<RobotState> state = world.robot(robot);
  if (!state) return state.error();
  std::vector<PersonObservation> out;
  for (const PersonId id : world.people()) {
    const Result<PersonState> person = world.person(id);
    if (!person) return person.error();
    PersonObservation o =
        observe_geometry(state->pose, person->pose, config.horizontal_fov_deg, config.max_range_m);
    o.person = id;
    if (o.in_field_of_view) {
      o.occluded =
          world.ray_cast_static({state->pose.x, state->pose.y}, {person->pose.x, person->pose.y})
              .hit;
    }
    out.push_back(o);
  }
  return out;
}

struct RobotCamera::Impl {
  RobotId robot;
  RobotCameraConfig config;
  std::unique_ptr<synth::FrameRenderer> renderer;
  int next_index = 0;
  // Per person: the motion of the gesture cue it performs (built once per cue).
  std::map<std::tuple<std::uint32_t, int, double>, std::shared_ptr<const synth::Motion>> motions;

  synth::CameraIntrinsics intrinsics() const {
    synth::CameraIntrinsics in;
    in.width_px = config.width_px;
    in.height_px = config.height_px;
    in.horizontal_fov_deg = config.horizontal_fov_deg;
    return in;
  }

  synth::FrameRenderer& get_renderer() {
    if (!renderer) {
      synth::SceneRequest request;
      request.environment = config.environment;
      request.lighting = config.conditions.lighting;
      request.seed = config.seed;
      // Clear the whole field of view of generated furniture: the world decides occlusion.
      request.keep_clear_until_m = config.max_range_m;
      request.keep_clear_half_width_m =
          config.max_range_m * std::tan(0.5 * config.horizontal_fov_deg * M_PI / 180.0);
      synth::CameraPose pose;
      pose.position = {0.0, config.height_m, 0.0};
      pose.pitch_rad = config.pitch_rad;
      synth::RendererOptions options;
      options.frame_period_s = 1.0 / config.fps;
      renderer = std::make_unique<synth::FrameRenderer>(synth::make_scene(request),
                                                        synth::Camera(intrinsics(), pose),
                                                        config.conditions, config.seed, options);
    }
    return *renderer;
  }

  synth::Actor actor_for(const PersonState& person, PersonId id, const PersonObservation& o) {
    synth::Actor actor;
    actor.traits = synth::performer_traits(person.performer_id);
    actor.skeleton = synth::make_skeleton(actor.traits);
    // Camera frame -> synth world: the optical axis is +z and the camera's left is +x.
    actor.placement.position = {o.distance_m * std::sin(o.bearing_rad), 0.0,
                                o.distance_m * std::cos(o.bearing_rad)};
    // The person's facing in the camera frame: towards the camera is bearing + pi.
    actor.placement.yaw_rad = o.bearing_rad + M_PI + o.relative_facing_rad;
    const auto key =
        std::make_tuple(id.index, static_cast<int>(person.gesture), person.gesture_start_s);
    auto& motion = motions[key];
    if (!motion) {
      synth::GestureStyle style;
      style.arm = actor.traits.dominant_arm;
      style.idle_seed = derive_seed(config.seed, id.index);
      style.null_activity = synth::NullActivity::kStanding;
      motion = std::make_shared<ShiftedMotion>(
          std::make_shared<synth::GestureMotion>(actor.skeleton, person.gesture, style),
          person.gesture_start_s);
    }
    actor.motion = motion;
    return actor;
  }

  Result<CameraFrame> render(const World& world, int index) {
    Result<std::vector<PersonObservation>> observations = observe_people(world, robot, config);
    if (!observations) return observations.error();
    CameraFrame frame;
    frame.time_s = world.time_s();
    frame.index = index;
    frame.observations = std::move(observations.value());
    std::vector<synth::Actor> actors;
    std::vector<PersonId> ids;
    for (const PersonObservation& o : frame.observations) {
      if (!o.visible()) continue;
      const Result<PersonState> person = world.person(o.person);
      if (!person) return person.error();
      actors.push_back(actor_for(*person, o.person, o));
      ids.push_back(o.person);
    }
    synth::RenderedFrame rendered = get_renderer().render(actors, frame.time_s, index);
    frame.image = std::move(rendered.image);
    for (std::size_t i = 0; i < ids.size(); ++i)
      frame.boxes.emplace_back(ids[i], rendered.boxes[i]);
    return frame;
  }
};

RobotCamera::RobotCamera(RobotId robot, RobotCameraConfig config)
    : impl_(std::make_unique<Impl>()) {
  impl_->robot = robot;
  impl_->config = config;
}
RobotCamera::~RobotCamera() = default;
RobotCamera::RobotCamera(RobotCamera&&) noexcept = default;
RobotCamera& RobotCamera::operator=(RobotCamera&&) noexcept = default;

Result<std::optional<CameraFrame>> RobotCamera::capture(const World& world) {
  const RobotCameraConfig& c = impl_->config;
  if (!(c.fps > 0) || c.width_px < 1 || c.height_px < 1 || !(c.horizontal_fov_deg > 0)) {
    return Error{"robot camera: fps, resolution and field of view must be positive"};
  }
  const double t = world.time_s();
  if (t + 1e-9 < impl_->next_index / c.fps) return std::optional<CameraFrame>{};
  // Frame k belongs at k / fps: the frame at t carries the index of the last slot reached.
  const int index = static_cast<int>(std::floor(t * c.fps + 1e-9));
  Result<CameraFrame> frame = impl_->render(world, index);
  if (!frame) return frame.error();
  impl_->next_index = index + 1;
  return std::optional<CameraFrame>(std::move(frame.value()));
}

Result<CameraFrame> RobotCamera::render_now(const World& world) {
  return impl_->render(world, static_cast<int>(std::floor(world.time_s() * impl_->config.fps)));
}

RobotId RobotCamera::robot() const {
  return impl_->robot;
}
const RobotCameraConfig& RobotCamera::config() const {
  return impl_->config;
}
double RobotCamera::focal_px() const {
  return impl_->intrinsics().focal_px();
}

}  // namespace digfleet::sim2d
