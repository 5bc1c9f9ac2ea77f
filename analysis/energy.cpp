#include "energy.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "error.hpp"

namespace protogal {

std::vector<double> specific_energies(const ParticleStore& p) {
  std::vector<double> e(p.size());
  for (size_t i = 0; i < p.size(); ++i) e[i] = 0.5 * p.vel[i].squaredNorm() + p.pot[i];
  return e;
}

DiffusionPoint energy_diffusion(const Snapshot& ref, const Snapshot& later,
                                std::vector<std::pair<double, double>>* deltas) {
  const auto e0 = specific_energies(ref.particles);
  const auto e1 = specific_energies(later.particles);
  std::unordered_map<uint64_t, size_t> index;
  index.reserve(ref.particles.size());
  for (size_t i = 0; i < ref.particles.size(); ++i) index.emplace(ref.particles.id[i], i);
  double sum = 0, sum2 = 0;
  size_t n = 0;
  if (deltas) deltas->clear();
  for (size_t j = 0; j < later.particles.size(); ++j) {
    const auto it = index.find(later.particles.id[j]);
    if (it == index.end() || e0[it->second] == 0) continue;
    const double d = (e1[j] - e0[it->second]) / e0[it->second];
    sum += d;
    sum2 += d * d;
    ++n;
    if (deltas) deltas->emplace_back(e0[it->second], d);
  }
  if (n < 2) throw InputError("energy diffusion: fewer than two particles common to both snapshots");
  DiffusionPoint pt;
  pt.time = later.header.time - ref.header.time;
  pt.n = n;
  pt.mean = sum / double(n);
  pt.S = std::sqrt(std::max(0.0, (sum2 - double(n) * pt.mean * pt.mean) / double(n - 1)));
  return pt;
}

DiffusionFit fit_diffusion(const std::vector<DiffusionPoint>& points) {
  double st2 = 0, sts = 0;
  std::vector<double> lx, ly;
  for (const auto& p : points) {
    if (!(p.time > 0) || !(p.S > 0)) continue;
    st2 += p.time * p.time;
    sts += p.time * p.S * p.S;
    lx.push_back(std::log(p.time));
    ly.push_back(std::log(p.S));
  }
  DiffusionFit f;
  if (lx.size() < 2) throw InputError("energy diffusion fit: need at least two snapshots after the first");
  f.D = sts / st2;
  const double n = double(lx.size());
  double mx = 0, my = 0;
  for (size_t i = 0; i < lx.size(); ++i) { mx += lx[i] / n; my += ly[i] / n; }
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < lx.size(); ++i) { sxx += (lx[i] - mx) * (lx[i] - mx); sxy += (lx[i] - mx) * (ly[i] - my); }
  f.slope = sxy / sxx;
  if (lx.size() > 2) {
    double rss = 0;
    for (size_t i = 0; i < lx.size(); ++i) {
      const double r = ly[i] - (my + f.slope * (lx[i] - mx));
      rss += r * r;
    }
    f.slope_error = std::sqrt(rss / (n - 2) / sxx);
  }
  return f;
}

ConservationSummary conservation_from_statistics(const CsvTable& t, const std::string& file) {
  if (t.rows.empty()) throw InputError("'" + file + "': no rows");
  auto col = [&](const char* name) { return t.values(name, file); };
  const auto time = col("time"), levels = col("levels"), dt = col("dt_min");
  // With cooling the conserved quantity is E_tot plus the energy radiated so far.
  auto E = col("E_tot");
  if (std::find(t.columns.begin(), t.columns.end(), "E_rad") != t.columns.end()) {
    const auto rad = col("E_rad");
    for (size_t i = 0; i < E.size(); ++i) E[i] += rad[i];
  }
  const std::vector<double> p[3] = {col("p_x"), col("p_y"), col("p_z")};
  const std::vector<double> L[3] = {col("L_x"), col("L_y"), col("L_z")};
  const std::vector<double> X[3] = {col("x_cm"), col("y_cm"), col("z_cm")};
  ConservationSummary s;
  s.rows = t.rows.size();
  s.final_time = time.back();
  s.min_step = dt[0];
  auto dist = [](const std::vector<double> v[3], size_t i) {
    return std::sqrt(std::pow(v[0][i] - v[0][0], 2) + std::pow(v[1][i] - v[1][0], 2) + std::pow(v[2][i] - v[2][0], 2));
  };
  for (size_t i = 0; i < s.rows; ++i) {
    s.max_rel_energy = std::max(s.max_rel_energy, std::fabs(E[i] - E[0]) / std::fabs(E[0]));
    s.max_momentum = std::max(s.max_momentum, dist(p, i));
    s.max_angular_momentum = std::max(s.max_angular_momentum, dist(L, i));
    s.max_com_shift = std::max(s.max_com_shift, dist(X, i));
    s.max_levels = std::max(s.max_levels, levels[i]);
    s.min_step = std::min(s.min_step, dt[i]);
  }
  return s;
}

}  // namespace protogal
