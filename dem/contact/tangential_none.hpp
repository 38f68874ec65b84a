// No tangential force: frictionless spheres.
#pragma once

#include "dem/particles.hpp"

namespace talus::dem::contact {

struct NoTangential {
  static constexpr bool has_history = false;
  Vec3 force(Vec3& /*spring*/, const Vec3& /*n*/, const Vec3& /*vt*/, double /*fn*/, double /*dt*/) const {
    return Vec3::Zero();
  }
  double energy(const Vec3& /*spring*/) const { return 0.0; }
};

}  // namespace talus::dem::contact
