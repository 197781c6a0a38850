#include "digfleet/synth/renderer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "body_geometry.hpp"
#include "digfleet/core/rng.hpp"
#include "texture.hpp"

namespace digfleet::synth {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNear = 0.05;          // near clipping distance (m)
constexpr double kSensorWidthMm = 4.8;  // a 1/3" sensor, typical of robot cameras
constexpr float kInf = std::numeric_limits<float>::infinity();

// ---------------------------------------------------------------------------------------------
// Background ray casting

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Vec3 normal{0, 1, 0};
  const SurfaceStyle* style = nullptr;
};

bool intersect_box(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi, double& t_hit,
                   Vec3& n) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  int axis = -1;
  double sign = 1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    double s = -1;
    if (ta > tb) std::swap(ta, tb), s = 1;
    if (ta > t0) t0 = ta, axis = a, sign = s;
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  t_hit = t0;
  n = Vec3::Zero();
  n[axis] = sign;
  return true;
}

bool intersect_sphere(const Vec3& o, const Vec3& d, const Vec3& c, double r, double& t_hit,
                      Vec3& n) {
  const Vec3 oc = o - c;
  const double b = oc.dot(d), cc = oc.squaredNorm() - r * r;
  const double disc = b * b - cc;
  if (disc < 0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-6) return false;
  t_hit = t;
  n = (o + d * t - c) / r;
  return true;
}

bool intersect_cylinder(const Vec3& o, const Vec3& d, const SceneObject& obj, double& t_hit,
                        Vec3& n) {
  const double dx = d.x(), dz = d.z();
  const double ox = o.x() - obj.centre.x(), oz = o.z() - obj.centre.z();
  const double a = dx * dx + dz * dz;
  if (a < 1e-12) return false;
  const double b = ox * dx + oz * dz, c = ox * ox + oz * oz - obj.radius_m * obj.radius_m;
  const double disc = b * b - a * c;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 1e-6) return false;
  const double y = o.y() + d.y() * t;
  if (y < obj.min.y() || y > obj.max.y()) return false;
  t_hit = t;
  n = Vec3{ox + dx * t, 0, oz + dz * t} / obj.radius_m;
  return true;
}

bool intersect_object(const Vec3& o, const Vec3& d, const SceneObject& obj, double& t, Vec3& n) {
  switch (obj.shape) {
    case SceneObject::Shape::kBox:
      return intersect_box(o, d, obj.min, obj.max, t, n);
    case SceneObject::Shape::kSphere:
      return intersect_sphere(o, d, obj.centre, obj.radius_m, t, n);
    case SceneObject::Shape::kCylinder:
      return intersect_cylinder(o, d, obj, t, n);
  }
  return false;
}

void bounds_of(const SceneObject& obj, Vec3& lo, Vec3& hi) {
  if (obj.shape == SceneObject::Shape::kBox) {
    lo = obj.min, hi = obj.max;
  } else if (obj.shape == SceneObject::Shape::kSphere) {
    lo = obj.centre - Vec3::Constant(obj.radius_m), hi = obj.centre + Vec3::Constant(obj.radius_m);
  } else {
    lo = {obj.centre.x() - obj.radius_m, obj.min.y(), obj.centre.z() - obj.radius_m};
    hi = {obj.centre.x() + obj.radius_m, obj.max.y(), obj.centre.z() + obj.radius_m};
  }
}

struct ScreenRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive-exclusive; empty when x0 >= x1
};

ScreenRect screen_rect(const Camera& camera, const Vec3& lo, const Vec3& hi) {
  const int w = camera.intrinsics().width_px, h = camera.intrinsics().height_px;
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{corner & 1 ? hi.x() : lo.x(), corner & 2 ? hi.y() : lo.y(),
                 corner & 4 ? hi.z() : lo.z()};
    const Vec3 c = camera.to_camera(p);
    if (c.z() < kNear) return {0, 0, w, h};  // straddles the camera plane: test everywhere
    const auto px = camera.project(c);
    u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x());
    v0 = std::min(v0, px.y()), v1 = std::max(v1, px.y());
  }
  ScreenRect r;
  r.x0 = std::clamp(static_cast<int>(std::floor(u0)) - 1, 0, w);
  r.x1 = std::clamp(static_cast<int>(std::ceil(u1)) + 1, 0, w);
  r.y0 = std::clamp(static_cast<int>(std::floor(v0)) - 1, 0, h);
  r.y1 = std::clamp(static_cast<int>(std::ceil(v1)) + 1, 0, h);
  return r;
}

Rgb sky_colour(const LightRig& light, const Vec3& d, std::int32_t seed, bool cloudy) {
  const double up = std::max(0.0, d.y());
  Rgb c = texture::mix(light.sky_horizon, light.sky_zenith, std::sqrt(up));
  if (light.hard_shadows) {
    const double sun = std::max(0.0, d.dot(light.key_direction));
    const double glow = std::pow(sun, 200.0) * 3.0 + std::pow(sun, 8.0) * 0.25;
    c = {c.r + static_cast<float>(glow), c.g + static_cast<float>(glow * 0.95),
         c.b + static_cast<float>(glow * 0.85)};
  }
  if (up > 0.01) {
    const double cloud = texture::value_noise(d.x() / up * 1.5, d.z() / up * 1.5, seed);
    const double amount = cloudy ? 0.5 : 0.25;
    c = texture::mix(c, light.sky_horizon, std::max(0.0, cloud - 0.45) * amount * 2);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// Layers: actors and props rasterized as shaded tapered capsules into a supersampled buffer.

struct Layer {
  int x0 = 0, y0 = 0, width = 0, height = 0;  // region in image pixels
  std::vector<float> premultiplied;           // width * height * 3, linear RGB
  std::vector<float> alpha;                   // width * height
  void reset(int x, int y, int w, int h) {
    x0 = x, y0 = y, width = w, height = h;
    premultiplied.assign(static_cast<std::size_t>(w) * h * 3, 0.f);
    alpha.assign(static_cast<std::size_t>(w) * h, 0.f);
  }
};

struct ProjectedPrimitive {
  Eigen::Vector2d a, b;  // image pixels
  double ra_px, rb_px;
  double za, zb;  // camera depth (m)
  double ra_m, rb_m;
  const Primitive* source;
};

std::vector<ProjectedPrimitive> project_primitives(const Camera& camera,
                                                   const std::vector<Primitive>& prims) {
  std::vector<ProjectedPrimitive> out;
  out.reserve(prims.size());
  const double f = camera.focal_px();
  for (const Primitive& p : prims) {
    Vec3 a = camera.to_camera(p.a), b = camera.to_camera(p.b);
    double ra = p.ra, rb = p.rb;
    if (a.z() < kNear && b.z() < kNear) continue;
    if (a.z() < kNear || b.z() < kNear) {  // clip the segment at the near plane
      const double s = (kNear - a.z()) / (b.z() - a.z());
      const Vec3 m = a + (b - a) * s;
      const double rm = ra + (rb - ra) * s;
      if (a.z() < kNear)
        a = m, ra = rm;
      else
        b = m, rb = rm;
    }
    out.push_back({camera.project(a), camera.project(b), ra * f / a.z(), rb * f / b.z(), a.z(),
                   b.z(), ra, rb, &p});
  }
  return out;
}

// Image-space bounds of projected primitives; false when nothing projects.
bool projected_bounds(const std::vector<ProjectedPrimitive>& prims, double& u0, double& v0,
                      double& u1, double& v1) {
  u0 = v0 = 1e18;
  u1 = v1 = -1e18;
  for (const auto& p : prims) {
    u0 = std::min({u0, p.a.x() - p.ra_px, p.b.x() - p.rb_px});
    u1 = std::max({u1, p.a.x() + p.ra_px, p.b.x() + p.rb_px});
    v0 = std::min({v0, p.a.y() - p.ra_px, p.b.y() - p.rb_px});
    v1 = std::max({v1, p.a.y() + p.ra_px, p.b.y() + p.rb_px});
  }
  return !prims.empty();
}

struct Shading {
  Vec3 light_camera;  // towards the key light, camera frame
  const LightRig* rig;
};

Rgb shade(const Primitive& p, const Rgb& albedo, const Vec3& n, const Shading& s) {
  const double diffuse = std::max(0.0, n.dot(s.light_camera));
  const LightRig& l = *s.rig;
  const double wrap = 0.8 + 0.2 * (-n.z());  // a little view-dependent darkening at silhouettes
  (void)p;
  return {
      static_cast<float>(
          albedo.r * (l.ambient * l.ambient_colour.r + l.key_intensity * l.key_colour.r * diffuse) *
          wrap),
      static_cast<float>(
          albedo.g * (l.ambient * l.ambient_colour.g + l.key_intensity * l.key_colour.g * diffuse) *
          wrap),
      static_cast<float>(
          albedo.b * (l.ambient * l.ambient_colour.b + l.key_intensity * l.key_colour.b * diffuse) *
          wrap)};
}

Rgb primitive_albedo(const Primitive& p, double y_world, double arc_m) {
  switch (p.pattern) {
    case ClothingPattern::kPlain:
      return p.albedo;
    case ClothingPattern::kStripes: {
      const double f = y_world / p.period_m - std::floor(y_world / p.period_m);
      return f < 0.5 ? p.albedo : p.secondary;
    }
    case ClothingPattern::kChecks: {
      const bool a = (y_world / p.period_m - std::floor(y_world / p.period_m)) < 0.5;
      const bool b = (arc_m / p.period_m - std::floor(arc_m / p.period_m)) < 0.5;
      return a != b ? p.albedo : texture::mix(p.albedo, p.secondary, 0.6);
    }
    case ClothingPattern::kSpeckle: {
      const double n = texture::value_noise(y_world * 60, arc_m * 60, 17);
      return texture::mix(p.albedo, p.secondary, n > 0.6 ? 0.7 : 0.0);
    }
  }
  return p.albedo;
}

class LayerRasterizer {
 public:
  // Rasterizes into the supersampled buffer and accumulates the area average into `layer`
  // with weight `weight` (for sub-frame motion blur).
  void rasterize(const std::vector<ProjectedPrimitive>& prims, const Shading& shading, int ss,
                 double weight, Layer& layer) {
    const int sw = layer.width * ss, sh = layer.height * ss;
    depth_.assign(static_cast<std::size_t>(sw) * sh, kInf);
    colour_.resize(static_cast<std::size_t>(sw) * sh * 3);
    const double ox = layer.x0, oy = layer.y0;
    for (const auto& p : prims) {
      const Eigen::Vector2d a = (p.a - Eigen::Vector2d(ox, oy)) * ss;
      const Eigen::Vector2d b = (p.b - Eigen::Vector2d(ox, oy)) * ss;
      const double ra = p.ra_px * ss, rb = p.rb_px * ss;
      const int i0 = std::max(0, static_cast<int>(std::floor(std::min(a.x() - ra, b.x() - rb))));
      const int i1 =
          std::min(sw, static_cast<int>(std::ceil(std::max(a.x() + ra, b.x() + rb))) + 1);
      const int j0 = std::max(0, static_cast<int>(std::floor(std::min(a.y() - ra, b.y() - rb))));
      const int j1 =
          std::min(sh, static_cast<int>(std::ceil(std::max(a.y() + ra, b.y() + rb))) + 1);
      if (i0 >= i1 || j0 >= j1) continue;
      const Eigen::Vector2d ab = b - a;
      const double len2 = std::max(ab.squaredNorm(), 1e-12);
      const Eigen::Vector2d axis =
          ab.squaredNorm() > 1e-12 ? Eigen::Vector2d(ab.normalized()) : Eigen::Vector2d(1, 0);
      const Primitive& src = *p.source;
      // Per row, only the span within r_max of the axis line: |n . (p - a)| <= r_max, with n
      // the unit normal of the axis. Cuts the work for diagonal limbs several-fold.
      const double r_max = std::max(ra, rb) + 1.0;
      const Eigen::Vector2d normal(-axis.y(), axis.x());
      const double c = normal.dot(a);
      for (int j = j0; j < j1; ++j) {
        const double py = j + 0.5;
        int span0 = i0, span1 = i1;
        if (std::abs(normal.x()) > 1e-6) {
          const double xa = (c - r_max - normal.y() * py) / normal.x() - 0.5;
          const double xb = (c + r_max - normal.y() * py) / normal.x() - 0.5;
          span0 = std::max(i0, static_cast<int>(std::floor(std::min(xa, xb))));
          span1 = std::min(i1, static_cast<int>(std::ceil(std::max(xa, xb))) + 1);
        }
        for (int i = span0; i < span1; ++i) {
          const double px = i + 0.5;
          const Eigen::Vector2d ap(px - a.x(), py - a.y());
          const double t = std::clamp(ap.dot(ab) / len2, 0.0, 1.0);
          const double r = ra + (rb - ra) * t;
          const double dx = ap.x() - ab.x() * t, dy = ap.y() - ab.y() * t;
          const double d2 = dx * dx + dy * dy;
          if (d2 >= r * r || r <= 0) continue;
          const double s2 = d2 / (r * r);
          const double nz = std::sqrt(1.0 - s2);
          const double r_m = p.ra_m + (p.rb_m - p.ra_m) * t;
          const float z = static_cast<float>(p.za + (p.zb - p.za) * t - r_m * nz);
          const std::size_t idx = static_cast<std::size_t>(j) * sw + i;
          if (z >= depth_[idx]) continue;
          depth_[idx] = z;
          const Vec3 n{dx / r, dy / r, -nz};
          const double side = (dx * -axis.y() + dy * axis.x()) / r;  // -1..1 across the limb
          const double y_world = src.y_a + (src.y_b - src.y_a) * t;
          const Rgb c = shade(src, primitive_albedo(src, y_world, side * r_m), n, shading);
          colour_[idx * 3 + 0] = c.r;
          colour_[idx * 3 + 1] = c.g;
          colour_[idx * 3 + 2] = c.b;
        }
      }
    }
    // Area-average down: coverage is the fraction of covered sub-pixels.
    const double norm = weight / (ss * ss);
    for (int y = 0; y < layer.height; ++y) {
      for (int x = 0; x < layer.width; ++x) {
        double r = 0, g = 0, bl = 0;
        int covered = 0;
        for (int j = 0; j < ss; ++j) {
          const std::size_t row = static_cast<std::size_t>(y * ss + j) * sw + x * ss;
          for (int i = 0; i < ss; ++i) {
            if (depth_[row + i] == kInf) continue;
            ++covered;
            r += colour_[(row + i) * 3];
            g += colour_[(row + i) * 3 + 1];
            bl += colour_[(row + i) * 3 + 2];
          }
        }
        if (covered == 0) continue;
        const std::size_t o = static_cast<std::size_t>(y) * layer.width + x;
        layer.alpha[o] += static_cast<float>(covered * norm);
        layer.premultiplied[o * 3] += static_cast<float>(r * norm);
        layer.premultiplied[o * 3 + 1] += static_cast<float>(g * norm);
        layer.premultiplied[o * 3 + 2] += static_cast<float>(bl * norm);
      }
    }
  }

 private:
  std::vector<float> depth_;
  std::vector<float> colour_;
};

// A standard normal table: per-frame sensor noise reads it from a random offset, which is far
// cheaper than drawing 921,600 normals a frame and indistinguishable in the image.
const std::vector<float>& noise_table() {
  static const std::vector<float> table = [] {
    std::vector<float> t(1 << 21);
    Rng rng(0x0153ull);
    for (auto& v : t) v = static_cast<float>(rng.normal());
    return t;
  }();
  return table;
}

// Linear [0, 1] -> sRGB 8-bit.
const std::array<std::uint8_t, 4096>& srgb_table() {
  static const std::array<std::uint8_t, 4096> table = [] {
    std::array<std::uint8_t, 4096> t{};
    for (int i = 0; i < 4096; ++i) {
      const double v = i / 4095.0;
      const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
      t[i] = static_cast<std::uint8_t>(std::clamp(std::lround(s * 255.0), 0L, 255L));
    }
    return t;
  }();
  return table;
}

struct Distractor {
  Actor actor;
};

struct MovingProp {
  Vec3 start;
  Vec3 velocity;  // m/s
  double radius_m;
  double bounce_hz;  // a ball bounces; 0 for sliding objects
  Rgb colour;
};

struct FoliageBlob {
  double x, y, rx, ry, angle_deg;  // image pixels
  double sway_px, sway_hz, phase;
  Rgb colour;
};

}  // namespace

double facing_yaw(const Vec3& position, const Vec3& camera_position) {
  const Vec3 d = camera_position - position;
  return std::atan2(d.x(), d.z());
}

double fog_transmission(double beta_per_m, double distance_m) {
  return std::exp(-beta_per_m * distance_m);
}

double fogged_intensity(double scene_radiance, double airlight, double beta_per_m,
                        double distance_m) {
  const double t = fog_transmission(beta_per_m, distance_m);
  return scene_radiance * t + airlight * (1 - t);
}

double circle_of_confusion_px(double focal_length_mm, double f_number, double focus_distance_m,
                              double distance_m, double pixel_pitch_mm) {
  if (focus_distance_m <= 0) return 0.0;
  const double f = focal_length_mm, d = distance_m * 1000.0, df = focus_distance_m * 1000.0;
  const double coc_mm = (f * f / f_number) * std::abs(d - df) / (d * (df - f));
  return coc_mm / pixel_pitch_mm;
}

// ---------------------------------------------------------------------------------------------

struct FrameRenderer::Impl {
  Scene scene;
  Camera camera;
  Conditions conditions;
  std::uint64_t seed;
  RendererOptions options;
  DegradationParameters degradation;
  SensorParameters sensor;
  cv::Mat background;  // CV_32FC3 linear RGB, fog and defocus applied
  cv::Mat depth;       // CV_32F distance along the ray (m); inf for sky
  std::vector<Distractor> distractors;
  std::vector<MovingProp> props;
  std::vector<FoliageBlob> foliage;
  double flicker_amplitude = 0;
  LayerRasterizer rasterizer;
  Layer layer;
  double focal_length_mm = 0, pixel_pitch_mm = 0;
  cv::Mat levels;  // per-frame scratch of the sensor stage: 12-bit levels

  void cast_background();
  void spawn_clutter();
  double lighting_gain(double t) const;
  Camera frame_camera(double t) const;
  void draw_shadow(cv::Mat& frame, const Camera& cam, const Vec3& centre, double radius,
                   double strength) const;
  bool render_layer(cv::Mat& frame, const Camera& cam,
                    const std::vector<std::vector<Primitive>>& subframes, double distance_m,
                    const std::vector<Primitive>* box_source, PersonBox* box);
};

FrameRenderer::FrameRenderer(Scene scene, const Camera& camera, Conditions conditions,
                             std::uint64_t seed, RendererOptions options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.scene = std::move(scene);
  m.camera = camera;
  m.conditions = conditions;
  m.seed = seed;
  m.options = options;
  m.degradation =
      options.degradation_override.value_or(degradation_parameters(conditions.degradation));
  m.sensor = sensor_parameters(conditions.sensor);
  const double half_fov = 0.5 * camera.intrinsics().horizontal_fov_deg * kPi / 180.0;
  m.focal_length_mm = 0.5 * kSensorWidthMm / std::tan(half_fov);
  m.pixel_pitch_mm = kSensorWidthMm / camera.intrinsics().width_px;
  m.cast_background();
  m.spawn_clutter();
}

FrameRenderer::~FrameRenderer() = default;

const Camera& FrameRenderer::camera() const {
  return impl_->camera;
}
const Scene& FrameRenderer::scene() const {
  return impl_->scene;
}

void FrameRenderer::set_camera(const Camera& camera) {
  const CameraPose& a = impl_->camera.pose();
  const CameraPose& b = camera.pose();
  const bool same =
      a.position == b.position && a.yaw_rad == b.yaw_rad && a.pitch_rad == b.pitch_rad &&
      a.roll_rad == b.roll_rad &&
      camera.intrinsics().width_px == impl_->camera.intrinsics().width_px &&
      camera.intrinsics().height_px == impl_->camera.intrinsics().height_px &&
      camera.intrinsics().horizontal_fov_deg == impl_->camera.intrinsics().horizontal_fov_deg;
  impl_->camera = camera;
  if (!same) impl_->cast_background();
}

void FrameRenderer::Impl::cast_background() {
  const int w = camera.intrinsics().width_px, h = camera.intrinsics().height_px;
  background.create(h, w, CV_32FC3);
  depth.create(h, w, CV_32F);
  const Vec3 o = camera.pose().position;
  const LightRig& light = scene.light;
  const auto tex_seed = static_cast<std::int32_t>(scene.seed & 0x7FFFFFFF);
  std::vector<ScreenRect> rects;
  rects.reserve(scene.objects.size());
  for (const auto& obj : scene.objects) {
    Vec3 lo, hi;
    bounds_of(obj, lo, hi);
    rects.push_back(screen_rect(camera, lo, hi));
  }
  const bool cloudy = light.contrast < 1.0;
  const double f = camera.focal_px();
  for (int y = 0; y < h; ++y) {
    auto* row = background.ptr<cv::Vec3f>(y);
    auto* drow = depth.ptr<float>(y);
    for (int x = 0; x < w; ++x) {
      const Vec3 d = camera.ray_direction(x + 0.5, y + 0.5);
      Hit hit;
      auto consider_plane = [&](int axis, double value, const SurfaceStyle* style,
                                double normal_sign) {
        if (std::abs(d[axis]) < 1e-12) return;
        const double t = (value - o[axis]) / d[axis];
        if (t > 1e-6 && t < hit.t) {
          hit.t = t;
          hit.normal = Vec3::Zero();
          hit.normal[axis] = normal_sign;
          hit.style = style;
        }
      };
      if (d.y() < 0) consider_plane(1, 0.0, &scene.ground, 1.0);
      if (scene.has_walls) {
        if (d.y() > 0) consider_plane(1, scene.ceiling_height_m, &scene.ceiling, -1.0);
        if (d.x() > 0) consider_plane(0, scene.half_width_m, &scene.walls, -1.0);
        if (d.x() < 0) consider_plane(0, -scene.half_width_m, &scene.walls, 1.0);
        if (d.z() > 0) consider_plane(2, scene.depth_m, &scene.walls, -1.0);
        if (d.z() < 0) consider_plane(2, -1.0, &scene.walls, 1.0);
      }
      for (std::size_t k = 0; k < scene.objects.size(); ++k) {
        const ScreenRect& r = rects[k];
        if (x < r.x0 || x >= r.x1 || y < r.y0 || y >= r.y1) continue;
        double t;
        Vec3 n;
        if (intersect_object(o, d, scene.objects[k], t, n) && t < hit.t) {
          hit.t = t, hit.normal = n, hit.style = &scene.objects[k].style;
        }
      }
      Rgb c;
      if (hit.style == nullptr) {
        c = sky_colour(light, d, tex_seed, cloudy);
        drow[x] = kInf;
      } else {
        const Vec3 p = o + d * hit.t;
        const double footprint = hit.t / (f * std::max(std::abs(hit.normal.dot(d)), 0.08));
        const Rgb albedo = texture::albedo(*hit.style, p, hit.normal, footprint, tex_seed);
        double diffuse = std::max(0.0, hit.normal.dot(light.key_direction));
        if (light.hard_shadows && diffuse > 0) {
          const Vec3 q = p + hit.normal * 1e-3;
          for (const auto& obj : scene.objects) {
            double t;
            Vec3 n;
            if (&obj.style != hit.style && intersect_object(q, light.key_direction, obj, t, n)) {
              diffuse = 0;
              break;
            }
          }
        }
        c = {static_cast<float>(albedo.r * (light.ambient * light.ambient_colour.r +
                                            light.key_intensity * light.key_colour.r * diffuse)),
             static_cast<float>(albedo.g * (light.ambient * light.ambient_colour.g +
                                            light.key_intensity * light.key_colour.g * diffuse)),
             static_cast<float>(albedo.b * (light.ambient * light.ambient_colour.b +
                                            light.key_intensity * light.key_colour.b * diffuse))};
        drow[x] = static_cast<float>(hit.t);
      }
      // Fog: Beer-Lambert by the distance along the ray; the sky is all airlight.
      if (degradation.fog_beta_per_m > 0) {
        const double tr =
            drow[x] == kInf ? 0.0 : fog_transmission(degradation.fog_beta_per_m, drow[x]);
        c = {static_cast<float>(c.r * tr + light.airlight.r * (1 - tr)),
             static_cast<float>(c.g * tr + light.airlight.g * (1 - tr)),
             static_cast<float>(c.b * tr + light.airlight.b * (1 - tr))};
      }
      row[x] = {c.r, c.g, c.b};
    }
  }
  // Defocus by depth: blend between copies blurred at the circle of confusion of each pixel.
  if (degradation.focus_distance_m > 0) {
    const std::array<double, 4> sigmas = {0.5, 1.0, 2.0, 4.0};
    std::array<cv::Mat, 4> blurred;
    for (std::size_t i = 0; i < sigmas.size(); ++i)
      cv::GaussianBlur(background, blurred[i], cv::Size(), sigmas[i]);
    cv::Mat sharp = background.clone();
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const float dist = depth.at<float>(y, x);
        const double coc = circle_of_confusion_px(focal_length_mm, degradation.aperture_f_number,
                                                  degradation.focus_distance_m,
                                                  dist == kInf ? 1e4 : dist, pixel_pitch_mm);
        const double sigma = coc / 2.0;  // Gaussian approximating a disc of diameter coc (generous)
        if (sigma < 0.25) continue;
        cv::Vec3f lo = sharp.at<cv::Vec3f>(y, x), hi = lo;
        double lo_s = 0, hi_s = 0;
        for (std::size_t i = 0; i < sigmas.size(); ++i) {
          if (sigmas[i] <= sigma) lo = blurred[i].at<cv::Vec3f>(y, x), lo_s = sigmas[i];
          if (sigmas[i] >= sigma) {
            hi = blurred[i].at<cv::Vec3f>(y, x), hi_s = sigmas[i];
            break;
          }
          hi = blurred[i].at<cv::Vec3f>(y, x), hi_s = sigmas[i];
        }
        const double wgt = hi_s > lo_s ? std::clamp((sigma - lo_s) / (hi_s - lo_s), 0.0, 1.0) : 0.0;
        background.at<cv::Vec3f>(y, x) =
            lo * static_cast<float>(1 - wgt) + hi * static_cast<float>(wgt);
      }
    }
  }
}

void FrameRenderer::Impl::spawn_clutter() {
  Rng rng(derive_seed(seed, 0xC1077E7ull));
  const int level = static_cast<int>(conditions.clutter);
  flicker_amplitude = std::array<double, 4>{0.0, 0.02, 0.05, 0.1}[level];
  const int people = std::array<int, 4>{0, 0, 1, 2}[level];
  const int objects = std::array<int, 4>{0, 1, 2, 3}[level];
  const Vec3 cam = camera.pose().position;
  const double yaw = camera.pose().yaw_rad;
  const Vec3 forward{std::sin(yaw), 0, std::cos(yaw)}, right{-std::cos(yaw), 0, std::sin(yaw)};
  for (int i = 0; i < people; ++i) {
    Distractor d;
    d.actor.traits = performer_traits(900000 + rng.uniform_int(0, 99999));
    d.actor.skeleton = make_skeleton(d.actor.traits);
    const double depth_m = rng.uniform(4.0, 35.0);
    const double half_view =
        depth_m * std::tan(0.5 * camera.intrinsics().horizontal_fov_deg * kPi / 180.0);
    GestureStyle style = random_gesture_style(Gesture::kNull, d.actor.traits, rng, 4.0);
    const bool walking = i == 0 || rng.bernoulli(0.5);
    style.null_activity = walking ? NullActivity::kWalkingAcross
                                  : (rng.bernoulli(0.5) ? NullActivity::kTalking
                                                        : NullActivity::kWavingToSomeoneElse);
    const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
    const double lateral =
        walking ? side * (half_view + 1.0) : side * rng.uniform(0.4, 0.9) * half_view;
    Vec3 position = cam + forward * depth_m + right * lateral;
    position.y() = 0;
    d.actor.placement.position = position;
    d.actor.placement.yaw_rad = walking ? std::atan2(-side * right.x(), -side * right.z())
                                        : facing_yaw(position, cam) + rng.uniform(-1.2, 1.2);
    d.actor.motion = std::make_shared<GestureMotion>(d.actor.skeleton, Gesture::kNull, style);
    distractors.push_back(std::move(d));
  }
  for (int i = 0; i < objects; ++i) {
    MovingProp p;
    const double depth_m = rng.uniform(3.0, 30.0);
    const double half_view =
        depth_m * std::tan(0.5 * camera.intrinsics().horizontal_fov_deg * kPi / 180.0);
    const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
    p.start = cam + forward * depth_m + right * (side * rng.uniform(0.3, 1.1) * half_view);
    p.velocity = -side * right * rng.uniform(0.6, 3.5) + forward * rng.uniform(-0.5, 0.5);
    p.radius_m = rng.uniform(0.1, 0.35);
    p.bounce_hz = rng.bernoulli(0.5) ? rng.uniform(0.8, 2.0) : 0.0;
    p.start.y() = p.radius_m;
    p.colour = {static_cast<float>(rng.uniform(0.05, 0.9)),
                static_cast<float>(rng.uniform(0.05, 0.9)),
                static_cast<float>(rng.uniform(0.05, 0.9))};
    props.push_back(p);
  }
  if (level >= 2) {
    const int w = camera.intrinsics().width_px, h = camera.intrinsics().height_px;
    const int blobs = level == 2 ? 2 : 4;
    for (int i = 0; i < blobs; ++i) {
      FoliageBlob b;
      const bool top = rng.bernoulli(0.6);
      b.x = top ? rng.uniform(0, w)
                : (rng.bernoulli(0.5) ? rng.uniform(-20, 30) : rng.uniform(w - 30, w + 20));
      b.y = top ? rng.uniform(-30, 20) : rng.uniform(0, h * 0.6);
      b.rx = rng.uniform(25, 80), b.ry = rng.uniform(15, 50), b.angle_deg = rng.uniform(0, 180);
      b.sway_px = rng.uniform(2, 10), b.sway_hz = rng.uniform(0.3, 1.2),
      b.phase = rng.uniform(0, 2 * kPi);
      const bool indoor = is_indoor(scene.environment);
      b.colour = indoor ? Rgb{0.15f, 0.2f, 0.1f}
                        : Rgb{static_cast<float>(rng.uniform(0.03, 0.1)),
                              static_cast<float>(rng.uniform(0.08, 0.2)), 0.03f};
      foliage.push_back(b);
    }
  }
}

double FrameRenderer::Impl::lighting_gain(double t) const {
  double gain = scene.light.exposure;
  if (flicker_amplitude > 0) {
    // Mains flicker at 100 Hz sampled at the frame rate aliases into a slow, irregular beat.
    gain *=
        1.0 + flicker_amplitude * std::sin(2 * kPi * 100.0 * t + static_cast<double>(seed % 1000));
  }
  if (conditions.lighting == Lighting::kSuddenChange) {
    // Events in 2 s bins: a light switched or a cloud passing, then auto-exposure recovers.
    const int bin_now = static_cast<int>(std::floor(t / 2.0));
    for (int bin = std::max(0, bin_now - 3); bin <= bin_now; ++bin) {
      Rng rng(derive_seed(seed, 0x5DDE7ull + static_cast<std::uint64_t>(bin)));
      if (!rng.bernoulli(bin == 0 ? 0.9 : 0.5)) continue;
      const double event_t = bin * 2.0 + rng.uniform(0.3, 1.9);
      if (t < event_t) continue;
      const double step = rng.bernoulli(0.5) ? rng.uniform(0.4, 0.7) : rng.uniform(1.5, 2.0);
      const double tau = rng.uniform(0.6, 1.5);
      gain *= 1.0 + (step - 1.0) * std::exp(-(t - event_t) / tau);
    }
  }
  return gain;
}

Camera FrameRenderer::Impl::frame_camera(double t) const {
  if (!conditions.camera_shake) return camera;
  Rng rng(derive_seed(seed, 0x5BA4Eull));
  CameraPose pose = camera.pose();
  double dyaw = 0, dpitch = 0, droll = 0;
  for (int k = 0; k < 3; ++k) {
    const double hz = rng.uniform(2.0, 9.0), a = rng.uniform(0.0004, 0.0025);
    dyaw += a * std::sin(2 * kPi * hz * t + rng.uniform(0, 2 * kPi));
    dpitch += a * std::sin(2 * kPi * hz * 1.3 * t + rng.uniform(0, 2 * kPi));
    droll += 0.5 * a * std::sin(2 * kPi * hz * 0.7 * t + rng.uniform(0, 2 * kPi));
  }
  pose.yaw_rad += dyaw, pose.pitch_rad += dpitch, pose.roll_rad += droll;
  return Camera(camera.intrinsics(), pose);
}

void FrameRenderer::Impl::draw_shadow(cv::Mat& frame, const Camera& cam, const Vec3& centre,
                                      double radius, double strength) const {
  // A soft elliptical shadow on the floor, stretched away from the key light.
  const LightRig& light = scene.light;
  Vec3 away{-light.key_direction.x(), 0, -light.key_direction.z()};
  const double horizontal = away.norm();
  const double elevation = std::atan2(light.key_direction.y(), std::max(horizontal, 1e-6));
  const double stretch = light.hard_shadows ? std::clamp(1.0 / std::tan(elevation), 0.3, 2.5) : 0.0;
  away = horizontal > 1e-6 ? Vec3(away / horizontal) : Vec3(0, 0, 1);
  const Vec3 c = centre + away * (radius * stretch * 1.6);
  const double along = radius * (1.0 + stretch * 2.2), across = radius;
  // Bounding square on the floor, projected.
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  const double extent = along + 0.2;
  for (int k = 0; k < 4; ++k) {
    const Vec3 p = c + Vec3{k & 1 ? extent : -extent, 0, k & 2 ? extent : -extent};
    const Vec3 q = cam.to_camera(p);
    if (q.z() < kNear) return;
    const auto px = cam.project(q);
    u0 = std::min(u0, px.x()), u1 = std::max(u1, px.x()), v0 = std::min(v0, px.y()),
    v1 = std::max(v1, px.y());
  }
  const int w = frame.cols, h = frame.rows;
  const int x0 = std::clamp(static_cast<int>(u0), 0, w),
            x1 = std::clamp(static_cast<int>(u1) + 1, 0, w);
  const int y0 = std::clamp(static_cast<int>(v0), 0, h),
            y1 = std::clamp(static_cast<int>(v1) + 1, 0, h);
  const Vec3 o = cam.pose().position;
  const Vec3 side{away.z(), 0, -away.x()};
  for (int y = y0; y < y1; ++y) {
    auto* row = frame.ptr<cv::Vec3f>(y);
    const float* drow = depth.ptr<float>(y);
    for (int x = x0; x < x1; ++x) {
      const Vec3 d = cam.ray_direction(x + 0.5, y + 0.5);
      if (d.y() >= 0) continue;
      const double t = -o.y() / d.y();
      if (drow[x] < t - 0.3) continue;  // something stands in front of the floor here
      const Vec3 p = o + d * t - c;
      const double a = p.dot(away) / along, b = p.dot(side) / across;
      const double e = a * a + b * b;
      if (e >= 1.0) continue;
      const double k = 1.0 - strength * (light.hard_shadows ? (e < 0.6 ? 1.0 : (1 - e) / 0.4)
                                                            : (1 - e) * (1 - e));
      row[x] *= static_cast<float>(k);
    }
  }
}

bool FrameRenderer::Impl::render_layer(cv::Mat& frame, const Camera& cam,
                                       const std::vector<std::vector<Primitive>>& subframes,
                                       double distance_m, const std::vector<Primitive>* box_source,
                                       PersonBox* box) {
  const int w = frame.cols, h = frame.rows;
  // Bounds over every sub-frame, so motion blur is not cut.
  std::vector<std::vector<ProjectedPrimitive>> projected;
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  double height_px = 0;
  for (const auto& prims : subframes) {
    projected.push_back(project_primitives(cam, prims));
    double a, b, c, d;
    if (projected_bounds(projected.back(), a, b, c, d)) {
      u0 = std::min(u0, a), v0 = std::min(v0, b), u1 = std::max(u1, c), v1 = std::max(v1, d);
      height_px = std::max(height_px, d - b);
    }
  }
  if (box != nullptr && box_source != nullptr) {
    const auto exact = project_primitives(cam, *box_source);
    double a, b, c, d;
    *box = PersonBox{};
    box->distance_m = distance_m;
    if (projected_bounds(exact, a, b, c, d) && c > 0 && a < w && d > 0 && b < h) {
      box->visible = true;
      box->clipped = a < 0 || b < 0 || c > w || d > h;
      const double x0 = std::clamp(a, 0.0, static_cast<double>(w)),
                   x1 = std::clamp(c, 0.0, static_cast<double>(w));
      const double y0 = std::clamp(b, 0.0, static_cast<double>(h)),
                   y1 = std::clamp(d, 0.0, static_cast<double>(h));
      box->x = x0, box->y = y0, box->width = x1 - x0, box->height = y1 - y0;
    }
  }
  if (u1 < u0) return false;
  const double coc = circle_of_confusion_px(focal_length_mm, degradation.aperture_f_number,
                                            degradation.focus_distance_m, std::max(distance_m, 0.2),
                                            pixel_pitch_mm);
  const double blur_sigma = coc / 2.0;
  const int pad = blur_sigma > 0.25 ? static_cast<int>(std::ceil(3 * blur_sigma)) + 1 : 1;
  const int x0 = std::clamp(static_cast<int>(std::floor(u0)) - pad, 0, w);
  const int x1 = std::clamp(static_cast<int>(std::ceil(u1)) + pad, 0, w);
  const int y0 = std::clamp(static_cast<int>(std::floor(v0)) - pad, 0, h);
  const int y1 = std::clamp(static_cast<int>(std::ceil(v1)) + pad, 0, h);
  if (x0 >= x1 || y0 >= y1) return false;
  const int ss = std::clamp(
      static_cast<int>(std::ceil(options.target_supersampled_height_px / std::max(height_px, 1.0))),
      options.min_supersample, options.max_supersample);
  layer.reset(x0, y0, x1 - x0, y1 - y0);
  const Shading shading{cam.direction_to_camera(scene.light.key_direction), &scene.light};
  const double weight = 1.0 / static_cast<double>(subframes.size());
  for (const auto& prims : projected) rasterizer.rasterize(prims, shading, ss, weight, layer);
  cv::Mat premultiplied(layer.height, layer.width, CV_32FC3, layer.premultiplied.data());
  cv::Mat alpha(layer.height, layer.width, CV_32F, layer.alpha.data());
  if (blur_sigma > 0.25) {
    cv::GaussianBlur(premultiplied, premultiplied, cv::Size(), blur_sigma);
    cv::GaussianBlur(alpha, alpha, cv::Size(), blur_sigma);
  }
  const double tr = fog_transmission(degradation.fog_beta_per_m, distance_m);
  const Rgb& air = scene.light.airlight;
  for (int y = 0; y < layer.height; ++y) {
    auto* row = frame.ptr<cv::Vec3f>(y0 + y);
    const float* pm = premultiplied.ptr<float>(y);
    const float* al = alpha.ptr<float>(y);
    for (int x = 0; x < layer.width; ++x) {
      const float a = std::min(al[x], 1.0f);
      if (a <= 0) continue;
      cv::Vec3f& dst = row[x0 + x];
      const float k = static_cast<float>(tr), fa = static_cast<float>(1 - tr) * a;
      dst[0] = dst[0] * (1 - a) + pm[x * 3] * k + air.r * fa;
      dst[1] = dst[1] * (1 - a) + pm[x * 3 + 1] * k + air.g * fa;
      dst[2] = dst[2] * (1 - a) + pm[x * 3 + 2] * k + air.b * fa;
    }
  }
  return true;
}

RenderedFrame FrameRenderer::render(std::span<const Actor> actors, double t, int frame_index) {
  Impl& m = *impl_;
  const Camera cam = m.frame_camera(t);
  cv::Mat frame;
  if (m.conditions.camera_shake) {
    // The static background moves with the camera: shift it by the image motion of a far point.
    const Vec3 far =
        m.camera.pose().position +
        m.camera.ray_direction(m.camera.intrinsics().cx(), m.camera.intrinsics().cy()) * 50.0;
    const auto p0 = m.camera.project(m.camera.to_camera(far));
    const auto p1 = cam.project(cam.to_camera(far));
    const cv::Matx23d shift(1, 0, p1.x() - p0.x(), 0, 1, p1.y() - p0.y());
    cv::warpAffine(m.background, frame, shift, m.background.size(), cv::INTER_LINEAR,
                   cv::BORDER_REPLICATE);
  } else {
    frame = m.background.clone();
  }

  // Everyone in the scene, far to near, so nearer layers cover farther ones.
  struct Item {
    const Actor* actor = nullptr;
    const MovingProp* prop = nullptr;
    int box_index = -1;
    double distance = 0;
    ActorPose pose;  // actors: the pose at t, computed once
  };
  std::vector<Item> items;
  const Vec3 cam_pos = m.camera.pose().position;
  auto horizontal_distance = [&](const Vec3& p) {
    return std::hypot(p.x() - cam_pos.x(), p.z() - cam_pos.z());
  };
  auto world_root = [](const Actor& a, const ActorPose& pose) {
    return actor_world_point(a, pose, pose.body.joints[kPelvis]);
  };
  for (std::size_t i = 0; i < actors.size(); ++i) {
    ActorPose pose = actors[i].motion->at(t);
    const double distance = horizontal_distance(world_root(actors[i], pose));
    items.push_back({&actors[i], nullptr, static_cast<int>(i), distance, std::move(pose)});
  }
  for (const auto& d : m.distractors) {
    ActorPose pose = d.actor.motion->at(t);
    const double distance = horizontal_distance(world_root(d.actor, pose));
    items.push_back({&d.actor, nullptr, -1, distance, std::move(pose)});
  }
  for (const auto& p : m.props)
    items.push_back({nullptr, &p, -1, horizontal_distance(p.start + p.velocity * t), {}});
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.distance > b.distance; });

  RenderedFrame out;
  out.boxes.resize(actors.size());
  const int subframes = std::max(1, m.degradation.motion_blur_subframes);
  const double exposure = m.degradation.exposure_fraction * m.options.frame_period_s;
  for (const Item& item : items) {
    std::vector<std::vector<Primitive>> layers;
    std::vector<Primitive> exact;
    if (item.actor != nullptr) exact = actor_primitives(*item.actor, item.pose);
    for (int s = 0; s < subframes; ++s) {
      const double ts = subframes == 1 ? t : t - exposure * (1.0 - (s + 0.5) / subframes);
      if (item.actor != nullptr) {
        layers.push_back(
            subframes == 1 ? exact : actor_primitives(*item.actor, item.actor->motion->at(ts)));
      } else {
        const MovingProp& p = *item.prop;
        Vec3 c = p.start + p.velocity * ts;
        if (p.bounce_hz > 0) c.y() = p.radius_m + 0.6 * std::abs(std::sin(kPi * p.bounce_hz * ts));
        layers.push_back({prop_primitive(c, p.radius_m, p.colour)});
      }
    }
    if (item.actor != nullptr) {
      const Vec3 ground = world_root(*item.actor, item.pose);
      const double strength =
          m.scene.light.hard_shadows ? 0.55 : (m.scene.light.contrast < 1 ? 0.2 : 0.35);
      m.draw_shadow(frame, cam, {ground.x(), 0, ground.z()},
                    0.32 * item.actor->skeleton.height_m / 1.7, strength);
    }
    PersonBox* box = item.box_index >= 0 ? &out.boxes[item.box_index] : nullptr;
    m.render_layer(frame, cam, layers, item.distance, item.actor != nullptr ? &exact : nullptr,
                   box);
  }

  for (const FoliageBlob& b : m.foliage) {
    const double sway = b.sway_px * std::sin(2 * kPi * b.sway_hz * t + b.phase);
    cv::ellipse(frame, cv::Point(static_cast<int>(b.x + sway), static_cast<int>(b.y + 0.3 * sway)),
                cv::Size(static_cast<int>(b.rx), static_cast<int>(b.ry)), b.angle_deg + sway, 0,
                360, cv::Scalar(b.colour.r, b.colour.g, b.colour.b), cv::FILLED);
  }

  if (m.degradation.gaussian_sigma_px > 0)
    cv::GaussianBlur(frame, frame, cv::Size(), m.degradation.gaussian_sigma_px);

  // Exposure and contrast as one affine map; sensor noise with variance read^2 + shot * signal
  // (OpenCV's vectorized arithmetic over the whole frame); 12-bit quantization; gamma by table.
  const double gain = m.lighting_gain(t);
  const double contrast = m.scene.light.contrast;
  const auto& noise = noise_table();
  const auto& srgb = srgb_table();
  Rng rng(derive_seed(m.seed, 0x0015Eull + static_cast<std::uint64_t>(frame_index)));
  const std::size_t values = static_cast<std::size_t>(frame.rows) * frame.cols * 3;
  const std::size_t cursor = rng.next_u64() % (noise.size() - values);
  // One fused pass the compiler vectorizes (this file is built with -fno-math-errno).
  const float scale = static_cast<float>(gain * contrast);
  const float offset = static_cast<float>(0.18 * (1.0 - contrast));
  const float read2 = static_cast<float>(m.sensor.read_noise * m.sensor.read_noise);
  const float shot = static_cast<float>(m.sensor.shot_gain);
  m.levels.create(1, static_cast<int>(values), CV_16U);
  {
    const float* src = frame.ptr<float>();
    const float* n = noise.data() + cursor;
    std::uint16_t* lv = m.levels.ptr<std::uint16_t>();
    for (std::size_t i = 0; i < values; ++i) {
      const float v = std::max(src[i] * scale + offset, 0.0f);
      const float noisy = v + std::sqrt(read2 + shot * v) * n[i];
      lv[i] = static_cast<std::uint16_t>(std::clamp(noisy * 4095.0f + 0.5f, 0.0f, 4095.0f));
    }
  }
  out.image.create(frame.rows, frame.cols, CV_8UC3);
  const std::uint16_t* level = m.levels.ptr<std::uint16_t>();
  std::uint8_t* dst = out.image.ptr<std::uint8_t>();
  for (std::size_t i = 0; i < values; i += 3) {  // RGB levels -> BGR bytes
    dst[i] = srgb[level[i + 2]];
    dst[i + 1] = srgb[level[i + 1]];
    dst[i + 2] = srgb[level[i]];
  }
  if (m.sensor.jpeg_quality > 0) {
    std::vector<std::uint8_t> bytes;
    cv::imencode(".jpg", out.image, bytes, {cv::IMWRITE_JPEG_QUALITY, m.sensor.jpeg_quality});
    out.image = cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  return out;
}

}  // namespace digfleet::synth
