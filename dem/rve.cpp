// Placeholder so the library links while the core is written.
#include "dem/rve.hpp"

namespace talus::dem {

Rve::Rve(RveParams params, Particles particles, const Mat3& L0)
    : params_(std::move(params)), particles_(std::move(particles)), L_(L0), Q_(Mat3::Identity()) {}

StressAverage Rve::advance(const Mat3&, double, int) { throw RveError("Rve::advance: not implemented yet"); }
double Rve::critical_time_step() const { return 0.0; }
std::size_t Rve::contact_count() const { return 0; }
double Rve::porosity() const { return 0.0; }
double Rve::coordination() const { return 0.0; }
std::size_t Rve::memory_bytes() const { return 0; }
Rve::State Rve::state() const { return {}; }
Rve Rve::restore(RveParams params, const State& s) { return Rve(std::move(params), s.particles, s.L); }

}  // namespace talus::dem
