#include "texture.hpp"

#include <algorithm>

namespace digfleet::synth::texture {

Rgb albedo(const SurfaceStyle& s, const Vec3& p, const Vec3& n, double fp, std::int32_t seed) {
  const bool vertical = std::abs(n.y()) < 0.5;
  // Surface coordinates: (x, z) on horizontal faces, (along-face, y) on vertical ones.
  const double u = vertical ? (std::abs(n.x()) > 0.5 ? p.z() : p.x()) : p.x();
  const double v = vertical ? p.y() : p.z();
  const double broad = value_noise(u * 0.7, v * 0.7, seed);
  switch (s.material) {
    case Material::kFloorTiles: {
      const double tu = std::floor(u / s.scale_m), tv = std::floor(v / s.scale_m);
      const double k = detail(s.scale_m, fp);
      const double tile = 0.85 + 0.3 * hash_unit(static_cast<int>(tu), static_cast<int>(tv), seed);
      Rgb c = scale(s.base, k * tile + (1 - k));
      const double grout =
          std::max(grid_lines(u, s.scale_m, 0.012, fp), grid_lines(v, s.scale_m, 0.012, fp));
      return mix(c, s.accent, grout * 0.8);
    }
    case Material::kCarpet: {
      const double fine =
          value_noise(u * 40, v * 40, seed) * detail(0.05, fp) + 0.5 * (1 - detail(0.05, fp));
      return scale(s.base, 0.8 + 0.3 * fine + 0.2 * broad);
    }
    case Material::kWallPaint: {
      Rgb c = scale(s.base, 0.93 + 0.1 * broad);
      if (vertical && std::abs(n.x()) > 0.5) {
        // Doors every `scale` metres along the wall, 0.9 m wide and 2.1 m tall; skirting board.
        const double f = u / s.scale_m - std::floor(u / s.scale_m);
        const int door_index = static_cast<int>(std::floor(u / s.scale_m));
        if (p.y() < 2.1 && f * s.scale_m < 0.9 && hash_unit(door_index, 7, seed) < 0.6)
          c = s.accent;
        if (p.y() < 0.1) c = scale(s.accent, 0.6);
      }
      return c;
    }
    case Material::kAsphalt: {
      const double fine =
          value_noise(u * 25, v * 25, seed) * detail(0.08, fp) + 0.5 * (1 - detail(0.08, fp));
      Rgb c = scale(s.base, 0.8 + 0.25 * fine + 0.15 * broad);
      double paint = 0;
      if (s.scale_m < 4.0) {  // parking stalls: lines across x every `scale`, bounded in rows
        const double row = v / 10.0 - std::floor(v / 10.0);
        if (row > 0.15 && row < 0.65) paint = grid_lines(u + 0.06, s.scale_m, 0.12, fp);
      } else {  // street: dashed centre line of 3 m dashes every `scale` metres
        const double along = v / s.scale_m - std::floor(v / s.scale_m);
        if (along < 3.0 / s.scale_m) paint = grid_lines(u + 0.075, 1e6, 0.15, fp);
      }
      return mix(c, s.accent, paint * 0.85);
    }
    case Material::kGrass: {
      const double blades =
          value_noise(u * 30, v * 30, seed) * detail(0.06, fp) + 0.5 * (1 - detail(0.06, fp));
      const double patches = value_noise(u * 0.25, v * 0.25, seed + 1);
      return scale(mix(s.base, s.accent, patches * 0.7), 0.7 + 0.5 * blades);
    }
    case Material::kFacade: {
      if (!vertical) return scale(s.base, 0.7);
      const double floor_f = p.y() / s.scale_m - std::floor(p.y() / s.scale_m);
      const double bay = u / (s.scale_m * 0.9);
      const double bay_f = bay - std::floor(bay);
      const double k = detail(s.scale_m * 0.4, fp);
      const bool window =
          floor_f > 0.3 && floor_f < 0.85 && bay_f > 0.25 && bay_f < 0.75 && p.y() > 1.0;
      const bool lit = hash_unit(static_cast<int>(std::floor(bay)),
                                 static_cast<int>(p.y() / s.scale_m), seed) < 0.15;
      const Rgb glass = lit ? Rgb{0.8f, 0.7f, 0.45f} : s.accent;
      const Rgb mean = mix(s.base, s.accent, 0.28);
      return window ? mix(mean, glass, k) : mix(mean, scale(s.base, 0.9 + 0.2 * broad), k);
    }
    case Material::kWood: {
      const double plank = std::floor(u / s.scale_m);
      const double k = detail(s.scale_m, fp);
      const double grain =
          value_noise(u * 3, v * 60, seed) * detail(0.03, fp) + 0.5 * (1 - detail(0.03, fp));
      const double tone = 0.85 + 0.3 * hash_unit(static_cast<int>(plank), 3, seed);
      return scale(mix(s.base, s.accent, grain * 0.5), k * tone + (1 - k));
    }
    case Material::kCarBody:
      return p.y() < 0.35 ? s.accent : scale(s.base, 0.9 + 0.2 * broad);
    case Material::kFoliage: {
      const double clumps = value_noise(p.x() * 4 + p.y() * 3, p.z() * 4 - p.y() * 2, seed);
      const double k = detail(0.25, fp);
      return mix(s.base, s.accent, clumps * k + 0.5 * (1 - k));
    }
    case Material::kConcrete:
      return scale(s.base, 0.85 + 0.25 * broad);
    case Material::kBark: {
      const double streak = value_noise(std::atan2(p.x(), p.z()) * 8, p.y() * 1.5, seed);
      return scale(s.base, 0.7 + 0.5 * streak);
    }
    case Material::kGlass:
      return mix(s.base, s.accent, 0.3 + 0.4 * std::max(0.0, n.y()));
    case Material::kSidewalk: {
      const double seams =
          std::max(grid_lines(u, s.scale_m, 0.01, fp), grid_lines(v, s.scale_m, 0.01, fp));
      return mix(scale(s.base, 0.9 + 0.2 * broad), s.accent, seams * 0.6);
    }
  }
  return s.base;
}

}  // namespace digfleet::synth::texture
