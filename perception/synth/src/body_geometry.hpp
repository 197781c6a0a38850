#pragma once
// The performer drawn as volumes (private to digfleet_synth): tapered capsules in world
// coordinates for every body part, hand and finger, coloured by the performer's traits.

#include <vector>

#include "digfleet/synth/renderer.hpp"

namespace digfleet::synth {

struct Primitive {
  Vec3 a, b;      // segment end points (world metres); a == b is a sphere
  double ra, rb;  // radius at a and at b (metres)
  Rgb albedo;
  Rgb secondary;  // pattern colour
  ClothingPattern pattern = ClothingPattern::kPlain;
  double period_m = 0.1;
  double y_a = 0, y_b = 0;  // world heights at a and b, for patterns
};

// A body-frame point of an actor at a pose, in world coordinates.
Vec3 actor_world_point(const Actor& actor, const ActorPose& pose, const Vec3& body_point);

std::vector<Primitive> actor_primitives(const Actor& actor, const ActorPose& pose);

Primitive prop_primitive(const Vec3& centre, double radius_m, const Rgb& colour);

}  // namespace digfleet::synth
