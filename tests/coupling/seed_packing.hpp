// A PreparedPacking for tests without a preparation run: the seed's FCC packing
// (design.md: 6x6x6 cells, d = 0.2 m, 2 m box, k_n = 2e7, k_t = 2e6, mu = 0.3,
// c = 20 N s/m) at rest and apart; the modulus is a stand-in (only the CFL uses it).
#pragma once

#include "coupling/prepared_packing.hpp"
#include "dem/packing.hpp"

// The seed's DEM step (design.md), s, and the coupled tests' MPM step: 28 substeps of 3.571e-5 s.
inline constexpr double kDtDem = 3.688e-5;
inline constexpr double kDtMpm = 1e-3;

// `box`: another side keeps the spheres and the lattice's cell count (3 cells in 6/7 m: the dense
// 7-cell packing's porosity with 108 spheres).
inline talus::coupling::PreparedPacking seed_fcc_packing(int cells = 6, const char* tangential = "history",
                                                         double box = 2.0) {
  using namespace talus;
  dem::Packing p = dem::fcc_packing(cells, box, 0.2, 2650.0);
  dem::RveParams params;  // its defaults are the seed's material
  params.contact.tangential = tangential;
  dem::Rve rve(params, std::move(p.particles), p.lattice);
  coupling::PreparedPacking out;
  out.params = params;
  out.state = rve.state();
  out.solid_density = 2650.0;
  out.porosity = rve.porosity();
  out.constrained_modulus = 1e6;
  out.dt = kDtDem;
  return out;
}
