#include "particles.hpp"

#include <stdexcept>
#include <type_traits>

namespace protogal {

size_t ParticleStore::count(int t) const {
  size_t n = 0;
  for (auto x : type) n += (x == t);
  return n;
}

std::array<uint64_t, num_types> ParticleStore::counts() const {
  std::array<uint64_t, num_types> c{};
  for (auto x : type) ++c[x];
  return c;
}

void ParticleStore::resize(size_t n, size_t n_gas) {
  type.resize(n);
  id.resize(n);
  mass.resize(n);
  pos.resize(n, Vec3::Zero());
  vel.resize(n, Vec3::Zero());
  acc.resize(n, Vec3::Zero());
  pot.resize(n, 0.0);
  softening_class.resize(n, 0);
  time_bin.resize(n, -1);
  for (auto* a : gas_arrays()) a->resize(n_gas, 0.0);
}

void ParticleStore::check_consistent() const {
  const size_t n = size();
  if (type.size() != n || mass.size() != n || pos.size() != n || vel.size() != n ||
      acc.size() != n || pot.size() != n || softening_class.size() != n || time_bin.size() != n)
    throw std::logic_error("particle store arrays differ in length");
  for (size_t i = 1; i < n; ++i)
    if (type[i] < type[i - 1]) throw std::logic_error("particle store not ordered by type");
  const size_t ng = count(type_gas);
  for (auto* a : const_cast<ParticleStore*>(this)->gas_arrays())
    if (a->size() != ng) throw std::logic_error("gas arrays do not match the number of gas particles");
}

void ParticleStore::remove_marked(const std::vector<uint8_t>& drop) {
  const size_t n = size(), ng = count(type_gas);
  size_t w = 0, wg = 0;
  for (size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    type[w] = type[i];
    id[w] = id[i];
    mass[w] = mass[i];
    pos[w] = pos[i];
    vel[w] = vel[i];
    acc[w] = acc[i];
    pot[w] = pot[i];
    softening_class[w] = softening_class[i];
    time_bin[w] = time_bin[i];
    if (i < ng) {
      for (auto* a : gas_arrays()) (*a)[wg] = (*a)[i];
      ++wg;
    }
    ++w;
  }
  for (auto* v : {&mass, &pot}) v->resize(w);
  for (auto* v : {&pos, &vel, &acc}) v->resize(w);
  type.resize(w);
  id.resize(w);
  softening_class.resize(w);
  time_bin.resize(w);
  for (auto* a : gas_arrays()) a->resize(wg);
}

void ParticleStore::permute(const std::vector<uint32_t>& order) {
  if (order.size() != size()) throw std::logic_error("ParticleStore::permute: the order is not one of this store");
  const size_t ng = internal_energy.size();
  for (size_t k = 0; k < ng; ++k)  // the gas arrays are read at order[k] for the first ng
    if (order[k] >= ng) throw std::logic_error("ParticleStore::permute: the order moves gas out of the gas's places");
  // One array at a time: a second store would double the memory of the start-up's peak.
  auto reorder = [&](auto& v) {
    std::remove_reference_t<decltype(v)> out(v.size());
    for (size_t k = 0; k < v.size(); ++k) out[k] = v[order[k]];
    v.swap(out);
  };
  reorder(type);
  reorder(id);
  reorder(mass);
  reorder(pos);
  reorder(vel);
  reorder(acc);
  reorder(pot);
  reorder(softening_class);
  reorder(time_bin);
  for (auto* a : gas_arrays()) reorder(*a);
}

double ParticleStore::total_mass() const {
  double m = 0;
  for (double x : mass) m += x;
  return m;
}

std::pair<Vec3, double> ParticleStore::mass_moment() const {
  Vec3 mx = Vec3::Zero();
  double m = 0;
  for (size_t i = 0; i < size(); ++i) {
    mx += mass[i] * pos[i];
    m += mass[i];
  }
  return {mx, m};
}

Vec3 ParticleStore::centre_of_mass() const {
  const auto [mx, m] = mass_moment();
  return m > 0 ? Vec3(mx / m) : Vec3::Zero();
}

}  // namespace protogal
