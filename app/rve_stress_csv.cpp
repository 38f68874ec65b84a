#include "app/rve_stress_csv.hpp"

#include "scene/number_text.hpp"

namespace talus::app {

const char* const kRveStressHeader =
    "t,Lxx,Lyy,Lzz,Lxy,Lxz,Lyz,particles,contacts,"
    "sc_xx,sc_yy,sc_zz,sc_xy,sc_xz,sc_yz,sc_yx,sc_zx,sc_zy,"
    "sr_xx,sr_yy,sr_zz,sr_xy,sr_xz,sr_yz,kinetic_energy,"
    "pressure,porosity,coordination,scatter_xx,scatter_yy,scatter_zz,scatter_xy,scatter_xz,scatter_yz,"
    // The deformation gradient since the start (lab frame), which the L columns stop being
    // once a thinning box has been re-based, and the number of re-bases so far.
    "F_xx,F_xy,F_xz,F_yx,F_yy,F_yz,F_zx,F_zy,F_zz,rebases";

std::string rve_csv_number(double v) { return scene::number_text(v, 15); }

std::string rve_stress_row(double t, const dem::Rve& rve, const dem::StressAverage& a) {
  const auto number = rve_csv_number;
  const dem::Mat3& L = rve.lattice();
  const dem::Mat3& c = a.contact;
  const dem::Mat3& r = a.reynolds;
  const dem::Mat3& d = a.scatter;
  const double pressure = -(c.trace() + r.trace()) / 3.0;
  std::string row = number(t);
  for (double v : {L(0, 0), L(1, 1), L(2, 2), L(0, 1), L(0, 2), L(1, 2)}) row += "," + number(v);
  row += "," + std::to_string(rve.particles().size()) + "," + std::to_string(a.contacts);
  for (double v : {c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(0, 2), c(1, 2), c(1, 0), c(2, 0), c(2, 1), r(0, 0), r(1, 1),
                   r(2, 2), r(0, 1), r(0, 2), r(1, 2), a.kinetic_energy, pressure, rve.porosity(), rve.coordination(),
                   d(0, 0), d(1, 1), d(2, 2), d(0, 1), d(0, 2), d(1, 2)})
    row += "," + number(v);
  const dem::Mat3 F = rve.deformation_gradient();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) row += "," + number(F(i, j));
  return row + "," + std::to_string(rve.rebases()) + "\n";
}

}  // namespace talus::app
