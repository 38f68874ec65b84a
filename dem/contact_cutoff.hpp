// The contact cut-off rule of an RVE, in one place, so that a scene check can refuse
// a box too small before an Rve is built. dem::Rve calls these at build (rve.cpp).
#pragma once

namespace talus::dem {

// The Verlet skin: RveParams::skin, or 0.1 x the smallest diameter when that is 0.
inline double verlet_skin(double skin_param, double r_min) { return skin_param > 0 ? skin_param : 0.2 * r_min; }

// The cut-off r_c = 2 r_max + skin (largest contact distance plus the skin); the box
// must stay at least 2 r_c wide along each axis (design.md, Validity).
inline double contact_cutoff(double r_max, double skin) { return 2.0 * r_max + skin; }

}  // namespace talus::dem
