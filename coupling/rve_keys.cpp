#include "coupling/rve_keys.hpp"

#include "dem/contact_cutoff.hpp"
#include "scene/number_text.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <string>
#include <vector>

namespace talus::coupling {

using scene::Kind;

void add_rve_keys(scene::Schema& s, const KeyScope& scope) {
  // A key with a type of its own (the packing's) keeps it where the scope has none.
  auto add = [&](scene::Key k) {
    k.path = scope.prefix + k.path;
    if (!scope.type_key.empty() || k.type_key.empty()) k.type_key = scope.type_key, k.for_types = scope.for_types;
    s.add(std::move(k));
  };
  // packing: talus rve offers an FCC lattice or a random polydisperse packing, each type
  // with its own keys; a dem_rve material (a typed scope) prepares random packings only.
  const bool alone = scope.type_key.empty();
  const std::vector<std::string> fcc{"fcc"}, random{"random"};
  const std::string own = alone ? "type" : "";  // packing.type, the packing table's own type key
  add({.path = "packing.type", .kind = Kind::string,
       .help = alone ? "initial packing: FCC lattice or random polydisperse" : "initial packing: random polydisperse",
       .default_value = alone ? "\"fcc\"" : "\"random\"",
       .choices = alone ? std::vector<std::string>{"fcc", "random"} : random});
  add({.path = "packing.box", .kind = Kind::real, .unit = "m", .help = "side of the initial cubic box",
       .default_value = "2.0", .min = 0.0, .min_exclusive = true});
  if (alone) {
    add({.path = "packing.cells", .kind = Kind::integer, .help = "fcc: unit cells per side (4 spheres each)",
         .default_value = "6", .min = 1, .max = 100, .type_key = own, .for_types = fcc});
    add({.path = "packing.diameter", .kind = Kind::real, .unit = "m", .help = "fcc: sphere diameter",
         .default_value = "0.2", .min = 0.0, .min_exclusive = true, .type_key = own, .for_types = fcc});
    add({.path = "packing.jitter", .kind = Kind::real, .unit = "m",
         .help = "fcc: every sphere displaced by a uniform random vector in [-jitter, jitter]^3 (0 = perfect "
                 "lattice; repeats of a study need distinct lattices: a perfect one's long-time state is chaotic in "
                 "the step)",
         .default_value = "0.0", .min = 0.0, .type_key = own, .for_types = fcc});
    add({.path = "packing.jitter_seed", .kind = Kind::integer, .help = "fcc: generator seed of the jitter",
         .default_value = "1", .min = 0, .type_key = own, .for_types = fcc});
  }
  add({.path = "packing.count", .kind = Kind::integer, .help = "random: number of spheres",
       .default_value = "463", .min = 1, .max = 10000000, .type_key = own, .for_types = random});
  add({.path = "packing.diameter_min", .kind = Kind::real, .unit = "m",
       .help = "random: smallest diameter (uniform in [min, max])", .default_value = "0.19", .min = 0.0,
       .min_exclusive = true, .type_key = own, .for_types = random});
  add({.path = "packing.diameter_max", .kind = Kind::real, .unit = "m", .help = "random: largest diameter",
       .default_value = "0.28", .min = 0.0, .min_exclusive = true, .type_key = own, .for_types = random});
  add({.path = "packing.seed", .kind = Kind::integer, .help = "random: generator seed (same seed, same packing)",
       .default_value = "1", .min = 0, .type_key = own, .for_types = random});
  // material
  add({.path = "material.density", .kind = Kind::real, .unit = "kg/m3", .help = "solid density of the spheres",
       .default_value = "2650.0", .min = 0.0, .min_exclusive = true});
  // contact law (paper Eqs. 10-17)
  add({.path = "contact.normal", .kind = Kind::string,
       .help = "normal law: hertz f_n = kn d^1.5 (paper), linear f_n = kn d", .default_value = "\"hertz\"",
       .choices = {"hertz", "linear"}});
  add({.path = "contact.kn", .kind = Kind::real, .unit = "N/m^1.5 (hertz), N/m (linear)",
       .help = "normal stiffness", .default_value = "2.0e7", .min = 0.0, .min_exclusive = true});
  add({.path = "contact.tangential", .kind = Kind::string,
       .help = "tangential law: incremental spring with history and Coulomb cap, or none",
       .default_value = "\"history\"", .choices = {"history", "none"}});
  // Effects (design.md "Effects a scene declares"): a key of an effect the scene does not
  // declare is refused naming its switch (contact.kt with contact.tangential = "none").
  const std::vector<std::string> history{"history"}, rolling{"elastic_plastic"}, viscous{"viscous"};
  add({.path = "contact.kt", .kind = Kind::real, .unit = "N/m", .help = "tangential stiffness",
       .default_value = "2.0e6", .min = 0.0, .switch_key = "tangential", .switched_on = history});
  add({.path = "contact.friction", .kind = Kind::real,
       .help = "Coulomb friction coefficient mu: tangential force capped at mu f_n", .default_value = "0.3",
       .min = 0.0, .switch_key = "tangential", .switched_on = history});
  add({.path = "contact.normal_damping", .kind = Kind::real, .unit = "N s/m", .help = "normal dashpot (0 = none)",
       .default_value = "0.0", .min = 0.0});
  add({.path = "contact.tangential_damping", .kind = Kind::real, .unit = "N s/m",
       .help = "tangential dashpot (0 = none)", .default_value = "0.0", .min = 0.0, .switch_key = "tangential",
       .switched_on = history});
  add({.path = "contact.rolling", .kind = Kind::string,
       .help = "rolling resistance: none, or elastic_plastic (Ai et al. 2011 model C: rolling spring k_r = 2.25 "
               "k_n' mu_r^2 R_r^2, torque capped at mu_r R_r f_n, R_r = r_i r_j/(r_i + r_j); needs effects.rotation)",
       .default_value = "\"none\"", .choices = {"none", "elastic_plastic"}});
  add({.path = "contact.rolling_friction", .kind = Kind::real,
       .help = "rolling friction coefficient mu_r: rolling torque capped at mu_r R_r f_n", .required = true,
       .min = 0.0, .switch_key = "rolling", .switched_on = rolling});
  add({.path = "contact.rolling_damping", .kind = Kind::real,
       .help = "rolling dashpot eta_r as a fraction of the critical 2 sqrt(I_r k_r) (0 = none; acts below the cap)",
       .default_value = "0.0", .min = 0.0, .max = 1.0, .switch_key = "rolling", .switched_on = rolling});
  // global damping (paper Eq. 14)
  add({.path = "damping.type", .kind = Kind::string,
       .help = "global damping of the particles' motion: viscous (paper Eq. 14) or none",
       .default_value = "\"viscous\"", .choices = {"viscous", "none"}});
  add({.path = "damping.coefficient", .kind = Kind::real, .unit = "N s/m",
       .help = "global viscous damping c in m a + c (v - v_ref) = f", .default_value = "20.0", .min = 0.0,
       .switch_key = "type", .switched_on = viscous});
  add({.path = "damping.reference", .kind = Kind::string,
       .help = "v_ref: mean_flow = U x (imposed flow), rest = 0 (paper's literal Eq. 14)",
       .default_value = "\"mean_flow\"", .choices = {"mean_flow", "rest"}, .switch_key = "type",
       .switched_on = viscous});
  // effects of the particles' motion and of the stress
  add({.path = "effects.rotation", .kind = Kind::boolean,
       .help = "particles rotate under their contact torques (false: their spins stay as they start, at rest in "
               "the lab; cheaper, and stiffer in shear)",
       .default_value = "true"});
  add({.path = "effects.reynolds_stress", .kind = Kind::boolean,
       .help = "the stress includes the Reynolds (kinetic) part sigma_R of the fluctuations (false: sigma = "
               "sigma_c, the sr_ columns are zero)",
       .default_value = "true"});
  // neighbour search
  add({.path = "neighbour.skin", .kind = Kind::real, .unit = "m",
       .help = "Verlet skin; 0 = 0.1 x smallest diameter", .default_value = "0.0", .min = 0.0});
}

dem::RveParams read_rve_params(const scene::Scene& s, const std::string& prefix) {
  auto key = [&](const char* k) { return prefix + k; };
  dem::RveParams p;
  p.contact.normal = s.string(key("contact.normal"));
  p.contact.kn = s.real(key("contact.kn"));
  p.contact.tangential = s.string(key("contact.tangential"));
  p.contact.normal_damping = s.real(key("contact.normal_damping"));
  if (p.contact.tangential == "history") {  // the keys of a declared effect only (the others are refused)
    p.contact.kt = s.real(key("contact.kt"));
    p.contact.friction = s.real(key("contact.friction"));
    p.contact.tangential_damping = s.real(key("contact.tangential_damping"));
  }
  p.rotation = s.boolean(key("effects.rotation"));
  p.reynolds_stress = s.boolean(key("effects.reynolds_stress"));
  p.contact.rolling = s.string(key("contact.rolling"));
  if (p.contact.rolling != "none") {
    if (!p.rotation) s.fail(key("contact.rolling"), "resists the rotation of particles, but " + key("effects.rotation") +
                                                       " = false (set it true, or contact.rolling = \"none\")");
    p.contact.rolling_friction = s.real(key("contact.rolling_friction"));
    p.contact.rolling_damping = s.real(key("contact.rolling_damping"));
  }
  if (s.string(key("damping.type")) == "viscous") {
    p.damping = s.real(key("damping.coefficient"));
    p.damping_reference = s.string(key("damping.reference")) == "rest" ? dem::DampingReference::rest
                                                                        : dem::DampingReference::mean_flow;
  } else {
    p.damping = 0.0;
  }
  p.skin = s.real(key("neighbour.skin"));
  return p;
}

namespace {

// Too few spheres cannot make a periodic box: compacted, its side must stay above 2 r_c (r_c =
// 2 r_max + skin, dem/rve.hpp), else a sphere touches its own image (the preparation then stops,
// which reads as numerical trouble). Refuses only the certain cases: the most solid volume
// (every diameter the largest) at the densest packing of spheres (Kepler, pi / sqrt(18)) in a
// cube (the widest box of a volume) against the smallest r_c.
void check_count_fills_a_box(const scene::Scene& s, const std::string& prefix) {
  auto key = [&](const char* k) { return prefix + k; };
  const double count = static_cast<double>(s.integer(key("packing.count")));
  const double d_min = s.real(key("packing.diameter_min")), d_max = s.real(key("packing.diameter_max"));
  const double skin = dem::verlet_skin(s.real(key("neighbour.skin")), d_min / 2);
  const double sphere = std::numbers::pi / 6 * d_max * d_max * d_max, densest = std::numbers::pi / std::sqrt(18.0);
  const double two_rc = 2 * dem::contact_cutoff(d_min / 2, skin), widest = std::cbrt(count * sphere / densest);
  if (widest >= two_rc) return;
  const double needed = std::ceil(two_rc * two_rc * two_rc * densest / sphere);
  s.fail(key("packing.count"),
         "is " + scene::number_text(count) + ": so few spheres cannot fill a periodic RVE box (compacted, its side is at "
         "most " + scene::number_text(widest) + " m, below twice the contact cutoff, " + scene::number_text(two_rc) +
         " m, so a sphere would touch its own image); use at least " + scene::number_text(needed) +
         " spheres (a few hundred make a representative packing)");
}

}  // namespace

dem::Packing read_packing(const scene::Scene& s, const std::string& prefix) {
  auto key = [&](const char* k) { return prefix + k; };
  const double box = s.real(key("packing.box")), density = s.real(key("material.density"));
  if (s.string(key("packing.type")) == "fcc") {
    try {
      const double jitter = s.real(key("packing.jitter"));
      try {
        return dem::fcc_packing(static_cast<int>(s.integer(key("packing.cells"))), box, s.real(key("packing.diameter")),
                                density, jitter, static_cast<std::uint64_t>(s.integer(key("packing.jitter_seed"))));
      } catch (const std::invalid_argument& e) {
        if (jitter > 0 && std::string(e.what()).find("jitter") != std::string::npos) s.fail(key("packing.jitter"), e.what());
        throw;
      }
    } catch (const std::invalid_argument& e) {
      s.fail(key("packing.diameter"), e.what());
    }
  }
  const double d_min = s.real(key("packing.diameter_min")), d_max = s.real(key("packing.diameter_max"));
  if (d_min > d_max) s.fail(key("packing.diameter_max"), "is smaller than " + key("packing.diameter_min"));
  check_count_fills_a_box(s, prefix);
  try {
    return dem::random_packing(static_cast<std::size_t>(s.integer(key("packing.count"))), box, d_min, d_max,
                               density, static_cast<std::uint64_t>(s.integer(key("packing.seed"))));
  } catch (const std::invalid_argument& e) {
    s.fail(key("packing.count"), e.what());
  }
}

std::string rve_params_difference(const dem::RveParams& stored, const dem::RveParams& scene_made,
                                  const std::string& prefix, const std::string& made_by) {
  const dem::ContactParams &a = stored.contact, &b = scene_made.contact;
  auto differ = [&](const char* key, const std::string& was, const std::string& is) {
    return prefix + key + ": " + made_by + " was made with " + was + ", the scene says " + is;
  };
  auto reference = [](dem::DampingReference r) { return r == dem::DampingReference::rest ? "rest" : "mean_flow"; };
  auto on_off = [](bool on) { return on ? "true" : "false"; };
  if (a.normal != b.normal) return differ("contact.normal", a.normal, b.normal);
  if (a.tangential != b.tangential) return differ("contact.tangential", a.tangential, b.tangential);
  if (a.rolling != b.rolling) return differ("contact.rolling", a.rolling, b.rolling);
  if (stored.rotation != scene_made.rotation)
    return differ("effects.rotation", on_off(stored.rotation), on_off(scene_made.rotation));
  if (stored.reynolds_stress != scene_made.reynolds_stress)
    return differ("effects.reynolds_stress", on_off(stored.reynolds_stress), on_off(scene_made.reynolds_stress));
  if (stored.damping_reference != scene_made.damping_reference)
    return differ("damping.reference", reference(stored.damping_reference), reference(scene_made.damping_reference));
  // The keys of an effect neither declares are compared by nobody (the scene cannot set them).
  const bool history = b.tangential == "history", rolling = b.rolling != "none";
  const std::tuple<const char*, bool, std::pair<double, double>> reals[] = {
      {"contact.kn", true, {a.kn, b.kn}},
      {"contact.kt", history, {a.kt, b.kt}},
      {"contact.friction", history, {a.friction, b.friction}},
      {"contact.normal_damping", true, {a.normal_damping, b.normal_damping}},
      {"contact.tangential_damping", history, {a.tangential_damping, b.tangential_damping}},
      {"contact.rolling_friction", rolling, {a.rolling_friction, b.rolling_friction}},
      {"contact.rolling_damping", rolling, {a.rolling_damping, b.rolling_damping}},
      {"damping.coefficient", true, {stored.damping, scene_made.damping}},
      {"neighbour.skin", true, {stored.skin, scene_made.skin}}};
  for (const auto& [key, in_force, v] : reals)  // != is false for NaN: a NaN stored value differs too
    if (in_force && !(v.first == v.second))
      return differ(key, scene::exact_number_text(v.first), scene::exact_number_text(v.second));
  return "";
}

bool defines_the_rve(const std::string& path) {
  for (const char* prefix : {"packing.", "material.", "contact.", "damping.", "neighbour.", "effects."})
    if (path.rfind(prefix, 0) == 0) return true;
  return false;
}

}  // namespace talus::coupling
