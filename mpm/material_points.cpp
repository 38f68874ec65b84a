#include "mpm/material_points.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace talus::mpm {

namespace {

template <class T>
void put(std::vector<std::byte>& out, const T* data, std::size_t n) {
  const auto* b = reinterpret_cast<const std::byte*>(data);
  out.insert(out.end(), b, b + n * sizeof(T));
}

template <class T>
void get(std::span<const std::byte>& in, T* data, std::size_t n) {
  const std::size_t bytes = n * sizeof(T);
  if (in.size() < bytes) throw std::runtime_error("material point image is truncated");
  std::memcpy(data, in.data(), bytes);
  in = in.subspan(bytes);
}

// Moves element `from` to `to` of a per-point block field of width w.
template <class T>
void move_block(std::vector<T>& v, std::size_t w, std::size_t from, std::size_t to) {
  if (from != to) std::move(v.begin() + w * from, v.begin() + w * (from + 1), v.begin() + w * to);
}

}  // namespace

template <int D>
void MaterialPoints<D>::reserve(std::size_t n) {
  id.reserve(n); mass.reserve(n); volume.reserve(n); volume0.reserve(n);
  position.reserve(D * n); velocity.reserve(D * n); deformation_gradient.reserve(D * D * n);
  velocity_gradient.reserve(9 * n); stress.reserve(9 * n); material.reserve(n); cost.reserve(n);
  state_values.reserve(kStateValues * n); state_object.reserve(n);
}

template <int D>
std::size_t MaterialPoints<D>::append(const Init& init, const MaterialTable& materials) {
  if (init.material < 0 || std::size_t(init.material) >= materials.size())
    throw std::invalid_argument("material point " + std::to_string(init.id) + ": material index " +
                                std::to_string(init.material) + " does not exist");
  const std::size_t p = size();
  id.push_back(init.id);
  mass.push_back(init.mass);
  volume.push_back(init.volume);
  volume0.push_back(init.volume);
  position.insert(position.end(), init.position.data(), init.position.data() + D);
  velocity.insert(velocity.end(), init.velocity.data(), init.velocity.data() + D);
  const MatD I = MatD::Identity();
  deformation_gradient.insert(deformation_gradient.end(), I.data(), I.data() + D * D);
  velocity_gradient.insert(velocity_gradient.end(), 9, 0.0);
  stress.insert(stress.end(), init.stress.data(), init.stress.data() + 9);
  material.push_back(init.material);
  state_values.insert(state_values.end(), kStateValues, 0.0);
  const Material& m = *materials[std::size_t(init.material)];
  state_object.push_back(m.make_state());
  m.init_state(state(p));
  if (const auto s0 = m.initial_stress(state(p))) sigma(p) = *s0;
  cost.push_back(m.cost(state(p)));
  return p;
}

template <int D>
void MaterialPoints<D>::keep_if(const std::vector<bool>& keep) {
  std::size_t to = 0;
  const std::size_t n = size();
  for (std::size_t from = 0; from < n; ++from) {
    if (!keep[from]) continue;
    if (from != to) {
      id[to] = id[from]; mass[to] = mass[from]; volume[to] = volume[from]; volume0[to] = volume0[from];
      material[to] = material[from]; cost[to] = cost[from];
      state_object[to] = std::move(state_object[from]);
      move_block(position, D, from, to);
      move_block(velocity, D, from, to);
      move_block(deformation_gradient, D * D, from, to);
      move_block(velocity_gradient, 9, from, to);
      move_block(stress, 9, from, to);
      move_block(state_values, kStateValues, from, to);
    }
    ++to;
  }
  id.resize(to); mass.resize(to); volume.resize(to); volume0.resize(to); material.resize(to); cost.resize(to);
  state_object.resize(to);
  position.resize(D * to); velocity.resize(D * to); deformation_gradient.resize(D * D * to);
  velocity_gradient.resize(9 * to); stress.resize(9 * to); state_values.resize(kStateValues * to);
}

template <int D>
void MaterialPoints<D>::remove(std::span<const std::size_t> slots) {
  std::vector<bool> keep(size(), true);
  for (std::size_t s : slots) {
    if (s >= size()) throw std::out_of_range("MaterialPoints::remove: slot out of range");
    keep[s] = false;
  }
  keep_if(keep);
}

template <int D>
void MaterialPoints<D>::clear() {
  keep_if(std::vector<bool>(size(), false));
}

template <int D>
void MaterialPoints<D>::pack(std::span<const std::size_t> slots, std::vector<std::byte>& out) const {
  const std::uint64_t count = slots.size();
  put(out, &count, 1);
  std::vector<std::byte> heavy;
  for (std::size_t p : slots) {
    put(out, &id[p], 1);
    put(out, &mass[p], 1);
    put(out, &volume[p], 1);
    put(out, &volume0[p], 1);
    put(out, position.data() + D * p, D);
    put(out, velocity.data() + D * p, D);
    put(out, deformation_gradient.data() + D * D * p, D * D);
    put(out, velocity_gradient.data() + 9 * p, 9);
    put(out, stress.data() + 9 * p, 9);
    put(out, &material[p], 1);
    put(out, &cost[p], 1);
    put(out, state_values.data() + kStateValues * p, kStateValues);
    heavy.clear();
    if (state_object[p]) state_object[p]->pack(heavy);
    const std::uint64_t bytes = heavy.size();
    put(out, &bytes, 1);
    out.insert(out.end(), heavy.begin(), heavy.end());
  }
}

template <int D>
std::size_t MaterialPoints<D>::unpack(std::span<const std::byte>& in, const MaterialTable& materials) {
  std::uint64_t count = 0;
  get(in, &count, 1);
  reserve(size() + count);
  for (std::uint64_t k = 0; k < count; ++k) {
    const std::size_t p = size();
    id.push_back(0); mass.push_back(0); volume.push_back(0); volume0.push_back(0);
    get(in, &id[p], 1);
    get(in, &mass[p], 1);
    get(in, &volume[p], 1);
    get(in, &volume0[p], 1);
    position.resize(D * (p + 1)); velocity.resize(D * (p + 1)); deformation_gradient.resize(D * D * (p + 1));
    velocity_gradient.resize(9 * (p + 1)); stress.resize(9 * (p + 1));
    state_values.resize(kStateValues * (p + 1));
    get(in, position.data() + D * p, D);
    get(in, velocity.data() + D * p, D);
    get(in, deformation_gradient.data() + D * D * p, D * D);
    get(in, velocity_gradient.data() + 9 * p, 9);
    get(in, stress.data() + 9 * p, 9);
    material.push_back(0);
    get(in, &material[p], 1);
    cost.push_back(0);
    get(in, &cost[p], 1);
    get(in, state_values.data() + kStateValues * p, kStateValues);
    std::uint64_t bytes = 0;
    get(in, &bytes, 1);
    if (material[p] < 0 || std::size_t(material[p]) >= materials.size())
      throw std::runtime_error("material point image: point " + std::to_string(id[p]) + " has material index " +
                               std::to_string(material[p]) + " not in this scene");
    if (in.size() < bytes) throw std::runtime_error("material point image is truncated");
    std::unique_ptr<MaterialState> obj = materials[std::size_t(material[p])]->make_state();
    if (bool(obj) != (bytes > 0))
      throw std::runtime_error("material point image: point " + std::to_string(id[p]) +
                               " heavy state does not match its material");
    if (obj) {
      std::span<const std::byte> heavy = in.first(bytes);
      obj->unpack(heavy);
      if (!heavy.empty()) throw std::runtime_error("material point image: heavy state length mismatch");
    }
    in = in.subspan(bytes);
    state_object.push_back(std::move(obj));
  }
  return count;
}

template class MaterialPoints<2>;
template class MaterialPoints<3>;

}  // namespace talus::mpm
