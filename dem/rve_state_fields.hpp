// The fields of an RVE state (Rve::State), described once: name, unit, shape and
// invariant. The HDF5 layout (dem/io/rve_hdf5.cpp), the byte image of a coupled
// point (coupling/rve_state_bytes.cpp), the value checks (dem/state_check.cpp),
// the rollback copy and Rve::restore() all walk these tables or take the fields
// as one struct (Rve::LatticeAndCounters, which the Rve keeps as stored), so a new
// field is one line here plus its member in that struct (or in Particles).
#pragma once

#include <tuple>
#include <type_traits>
#include <utility>

#include "dem/rve.hpp"

namespace talus::dem {

// Version of the stored state, shared by the HDF5 layout and the byte image.
// 3: v the peculiar velocity c', omega the spin relative to the frame, Q0, the
// energy ledger; 4: the frame spin w' of the last step (a restart books the
// spin's change like an uninterrupted run). A version-3 state still loads: its
// later fields keep the defaults of Rve::State (the frame spin unknown, as
// every restore before version 4); 5: the rolling springs and the rolling work
// (absent before: no rolling resistance). Versions 1 and 2 are refused (rve_hdf5.cpp).
inline constexpr int state_version = 5;
inline constexpr int oldest_state_version = 3;

// What a field's values must satisfy (dem/state_check.cpp).
enum class Invariant {
  any,         // no constraint (a flag)
  finite,      // every component finite
  positive,    // finite and > 0, each element
  lattice,     // finite, upper triangular, positive diagonal
  rotation,    // orthonormal to 1e-12 with det > 0 (a file's values: finite; restore() checks the rest)
  unimodular,  // integer, det = 1 (restore())
  time,        // finite and >= 0
  count,       // a counter <= 2^48 (past it t + dt no longer adds up)
  springs,     // finite forces on pairs i < j < particles (the pairs: restore())
  ledger,      // finite terms, the kinetic and stored ones >= 0
};

enum class Extent {
  one,        // one value: scalar, 3-vector, 3 x 3
  particles,  // one per particle: N or N x 3
  list,       // a list of its own length (K springs)
};

struct FieldInfo {
  const char* name;   // HDF5 dataset (or group), byte image field, and its name in a file's messages
  const char* title;  // its name in restore()'s messages (the API's words)
  const char* unit;
  const char* shape;  // as stored, for the docs
  Extent extent;
  Invariant invariant;
  int since = oldest_state_version;  // the first state version that holds it
  bool constant = false;             // fixed by the packing: not in the rollback copy
};

// A field and where it lives: `get` maps the owner (Particles or Rve::State,
// const or not) to the member.
template <class Get>
struct Field {
  FieldInfo info;
  Get get;
};
template <class Get>
Field(FieldInfo, Get) -> Field<Get>;

#define TALUS_MEMBER(m) [](auto& owner) -> auto& { return owner.m; }

// Per particle, in Particles (RVE-frame components, Rve::State's comment).
inline constexpr auto particle_fields = std::make_tuple(
    Field{{"particles/x", "position x", "m", "N x 3", Extent::particles, Invariant::finite}, TALUS_MEMBER(x)},
    Field{{"particles/v", "velocity v", "m/s", "N x 3", Extent::particles, Invariant::finite}, TALUS_MEMBER(v)},
    Field{{"particles/omega", "angular velocity omega", "rad/s", "N x 3", Extent::particles, Invariant::finite},
          TALUS_MEMBER(omega)},
    Field{{"particles/force", "force", "N", "N x 3", Extent::particles, Invariant::finite}, TALUS_MEMBER(force)},
    Field{{"particles/torque", "torque", "N m", "N x 3", Extent::particles, Invariant::finite}, TALUS_MEMBER(torque)},
    Field{{"particles/radius", "radius", "m", "N", Extent::particles, Invariant::positive, oldest_state_version, true},
          TALUS_MEMBER(radius)},
    Field{{"particles/mass", "mass", "kg", "N", Extent::particles, Invariant::positive, oldest_state_version, true},
          TALUS_MEMBER(mass)},
    Field{{"particles/inertia", "inertia", "kg m^2", "N", Extent::particles, Invariant::positive,
           oldest_state_version, true},
          TALUS_MEMBER(inertia)});

// The rest of Rve::State, in the order of the byte image (new fields last).
inline constexpr auto state_fields = std::make_tuple(
    Field{{"L", "lattice L", "m", "3 x 3", Extent::one, Invariant::lattice}, TALUS_MEMBER(L)},
    Field{{"Q", "frame rotation Q", "-", "3 x 3", Extent::one, Invariant::rotation}, TALUS_MEMBER(Q)},
    Field{{"L0", "reference lattice L0", "m", "3 x 3", Extent::one, Invariant::lattice}, TALUS_MEMBER(L0)},
    Field{{"Q0", "initial frame Q0", "-", "3 x 3", Extent::one, Invariant::rotation}, TALUS_MEMBER(Q0)},
    Field{{"basis", "basis change B", "-", "3 x 3 int64", Extent::one, Invariant::unimodular}, TALUS_MEMBER(basis)},
    Field{{"rebases", "rebases", "-", "scalar uint64", Extent::one, Invariant::count}, TALUS_MEMBER(rebases)},
    Field{{"L_at_build", "L_at_build", "m", "3 x 3", Extent::one, Invariant::lattice}, TALUS_MEMBER(L_at_build)},
    Field{{"x_at_build", "x_at_build", "m", "N x 3", Extent::particles, Invariant::finite}, TALUS_MEMBER(x_at_build)},
    Field{{"history", "history", "N", "i, j (K uint32), force (K x 3)", Extent::list, Invariant::springs},
          TALUS_MEMBER(history)},
    Field{{"time", "time", "s", "scalar", Extent::one, Invariant::time}, TALUS_MEMBER(time)},
    Field{{"steps", "steps", "-", "scalar uint64", Extent::one, Invariant::count}, TALUS_MEMBER(steps)},
    Field{{"neighbour_builds", "neighbour_builds", "-", "scalar uint64", Extent::one, Invariant::count},
          TALUS_MEMBER(neighbour_builds)},
    Field{{"energy", "energy ledger", "J", "energy_<term> scalars", Extent::one, Invariant::ledger},
          TALUS_MEMBER(energy)},
    Field{{"frame_spin", "frame spin w'", "rad/s", "3", Extent::one, Invariant::finite, 4}, TALUS_MEMBER(frame_spin)},
    Field{{"frame_spin_known", "frame_spin_known", "-", "scalar uint8", Extent::one, Invariant::any, 4},
          TALUS_MEMBER(frame_spin_known)},
    Field{{"history/rolling", "rolling springs", "N m", "K x 3 (one per history entry, or none)", Extent::list,
           Invariant::finite, 5},
          TALUS_MEMBER(rolling)});

#undef TALUS_MEMBER

// The terms of the energy ledger (HDF5: one scalar dataset "energy_<name>" each).
struct LedgerTerm {
  const char* name;
  double EnergyLedger::*value;
  bool non_negative;  // a sum of squares or spring energies (the dissipations may round below 0)
  int since = oldest_state_version;  // the first state version that holds it
};
inline constexpr LedgerTerm ledger_terms[] = {
    {"energy_imposed_work", &EnergyLedger::imposed_work, false}, {"energy_kinetic", &EnergyLedger::kinetic, true},
    {"energy_stored", &EnergyLedger::stored, true},              {"energy_friction", &EnergyLedger::friction, false},
    {"energy_dashpot", &EnergyLedger::dashpot, false},           {"energy_damping", &EnergyLedger::damping, false},
    {"energy_kinetic0", &EnergyLedger::kinetic0, true},          {"energy_stored0", &EnergyLedger::stored0, true},
    {"energy_rolling", &EnergyLedger::rolling, false, 5}};

// f(field) for every field of a table, in order.
template <class Table, class F>
void for_each_field(const Table& table, F&& f) {
  std::apply([&](const auto&... field) { (f(field), ...); }, table);
}

// f(info, member) for every field of a state (particle fields first), with
// the member of `s` (const or not).
// A packing's shared constants (SharedArray) are handed over as their values: a reader fills
// a vector that then becomes the state's own array.
template <class State, class F>
void for_each_state_field(State& s, F&& f) {
  for_each_field(particle_fields, [&](const auto& field) {
    auto& member = field.get(s.particles);
    if constexpr (requires { member.values(); }) {
      if constexpr (std::is_const_v<std::remove_reference_t<decltype(member)>>) {
        f(field.info, member.values());
      } else {
        auto values = member.values();
        f(field.info, values);
        member = std::move(values);
      }
    } else {
      f(field.info, member);
    }
  });
  for_each_field(state_fields, [&](const auto& field) { f(field.info, field.get(s)); });
}

}  // namespace talus::dem
