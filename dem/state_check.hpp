// Values of a stored RVE state (an HDF5 checkpoint, a coupled point's byte image)
// checked as strictly as scene values, before Rve::restore() checks the
// structure (lengths, pairs, x_at_build). Each message names the field by its
// dataset name in the HDF5 layout (dem/io/rve_hdf5.hpp), e.g. 'particles/omega',
// and the particle; the caller prefixes the file. Throws std::invalid_argument.
#pragma once

#include <string>

#include "dem/rve.hpp"

namespace talus::dem {

// Which names the messages use: a file's dataset names ('particles/omega'), or
// the API's words for Rve::restore() ("angular velocity omega").
enum class StateNames { files, api };

// The per-field checks of dem/rve_state_fields.hpp, in that table's order,
// each message "<prefix><field> <what is wrong>". `restore` adds what an Rve
// relies on beyond a value no run can write: one entry per particle, rotations
// orthonormal to 1e-12 (det > 0), det B = 1, springs on pairs i < j < N.
// Throws std::invalid_argument.
void check_state_fields(const Rve::State& state, StateNames names, bool restore, const std::string& prefix = "");

// What no run can write, whatever its time step: non-finite numbers, radii,
// masses or inertias <= 0, a lattice (L, L0, L_at_build) not upper triangular
// with a positive diagonal, negative kinetic or stored energy, counters past
// 2^48 (a double time no longer advances by dt there), more re-bases than steps,
// a clock whose time and steps disagree about having started.
void check_state_values(const Rve::State& state);

// The stored parameters of a law: finite, kn > 0, the other constants >= 0
// (named 'params/kn', ...). Whether they are the scene's is the caller's check.
void check_param_values(const RveParams& params);

// What the run's guards would not let a state with time step `dt` (s) hold.
// The high-rate guard stops a step once |c| dt exceeds flow_step_limit r_min,
// so a saved state has |c_i| dt <= flow_step_limit r_min; the next step's half
// kick then adds (dt/2) f_i / m_i to a velocity the guard also bounds, so
// |f_i| dt^2 / (2 m_i) <= 2 flow_step_limit r_min. Spins are not guarded; a
// surface speed |omega_i| r_i whose travel in one step exceeds a whole smallest
// radius (4x the guard's translational limit: contacts drive spins through the
// slip of two guarded particles plus the mean flow across them) is refused, and
// the torque the same way as the force. `dt` should be the step the state was
// made with (a restart that changes dt must not refuse a state its own run made).
void check_state_rates(const Rve::State& state, double dt);

// The springs of the contact history against the laws of `params` that made
// them, at the overlaps of the stored positions (a state is saved after a
// force evaluation, so the springs belong to those positions). The pair loop
// caps a tangential spring at mu f_n and a rolling spring at mu_r R_r f_n and
// releases both as the contact opens, so an entry of a pair that does not
// touch holds zero and a touching one at most its cap, to 1e-9 relative (the
// round-off of one cap) and 1e-12 of the box in the overlap. A dashpot raises
// f_n (normal) and the sticking spring (tangential) by its force: the relative
// contact speed is bounded by the stored speeds (the normal one without the
// spins), kicks and `flow_rate` |l| (1/s, a bound of |U'|; infinity when the
// caller does not know it), and an
// approach by one that closes r_i + r_j in one step of `dt` (s, the step the
// state was made with): past it the spheres pass through each other. The
// message names 'history' or 'history/rolling', the entry, the pair, the
// value and the bound. Throws std::invalid_argument.
void check_state_springs(const Rve::State& state, const RveParams& params, double dt, double flow_rate);

}  // namespace talus::dem
