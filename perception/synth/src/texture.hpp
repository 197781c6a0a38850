#pragma once
// Procedural surface textures for the background (private to digfleet_synth). Each pattern fades
// to its mean where a pixel's footprint exceeds the pattern's detail, the prefiltering a real
// lens and sensor apply, so distant floors do not alias into moire.

#include <cmath>
#include <cstdint>

#include "digfleet/synth/scene.hpp"

namespace digfleet::synth::texture {

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 0x8DA6B343u ^
                    static_cast<std::uint32_t>(y) * 0xD8163841u ^
                    static_cast<std::uint32_t>(z) * 0xCB1AB31Fu;
  h ^= h >> 13;
  h *= 0x85EBCA6Bu;
  h ^= h >> 16;
  return h;
}
inline double hash_unit(std::int32_t x, std::int32_t y, std::int32_t z = 0) {
  return (hash3(x, y, z) & 0xFFFFFF) / static_cast<double>(0x1000000);
}

// Smooth value noise in [0, 1] on a unit lattice.
inline double value_noise(double x, double y, std::int32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int32_t>(fx), iy = static_cast<std::int32_t>(fy);
  double u = x - fx, v = y - fy;
  u = u * u * (3 - 2 * u);
  v = v * v * (3 - 2 * v);
  const double a = hash_unit(ix, iy, seed), b = hash_unit(ix + 1, iy, seed);
  const double c = hash_unit(ix, iy + 1, seed), d = hash_unit(ix + 1, iy + 1, seed);
  return (a + (b - a) * u) * (1 - v) + (c + (d - c) * u) * v;
}

// Weight of a pattern of period `period_m` under a pixel footprint of `footprint_m`: 1 when
// resolved, falling to 0 as it approaches the Nyquist limit.
inline double detail(double period_m, double footprint_m) {
  const double x = footprint_m / period_m;
  return x >= 0.5 ? 0.0 : 1.0 - 2.0 * x;
}

inline Rgb mix(const Rgb& a, const Rgb& b, double t) {
  const auto f = static_cast<float>(t);
  return {a.r + (b.r - a.r) * f, a.g + (b.g - a.g) * f, a.b + (b.b - a.b) * f};
}
inline Rgb scale(const Rgb& a, double k) {
  const auto f = static_cast<float>(k);
  return {a.r * f, a.g * f, a.b * f};
}

// 1 inside the thin lines of a grid of period p with line width w (both metres), faded by
// footprint towards their mean coverage w / p.
inline double grid_lines(double x, double p, double w, double footprint_m) {
  const double f = x / p - std::floor(x / p);
  const double line = f * p < w ? 1.0 : 0.0;
  const double k = detail(w * 2, footprint_m);
  return line * k + (w / p) * (1 - k);
}

Rgb albedo(const SurfaceStyle& style, const Vec3& p, const Vec3& normal, double footprint_m,
           std::int32_t seed);

}  // namespace digfleet::synth::texture
