#include "map.hpp"

#include <gsl/gsl_integration.h>

#include <cmath>
#include <memory>
#include <numeric>

#include "error.hpp"
#include "galaxy.hpp"
#include "kernel.hpp"
#include "log.hpp"
#include "octree.hpp"
#include "sph_density.hpp"

namespace protogal {

namespace {

struct ProjectedTable {
  static constexpr int n = 2000;
  std::vector<double> f;
  ProjectedTable() : f(n + 1) {
    std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> ws(
        gsl_integration_workspace_alloc(200), gsl_integration_workspace_free);
    for (int k = 0; k <= n; ++k) {
      const double q = 2.0 * k / n;
      if (q >= 2) {
        f[k] = 0;
        continue;
      }
      struct Ctx {
        double q;
      } c{q};
      gsl_function F;
      F.function = [](double s, void* p) {
        const double q = static_cast<Ctx*>(p)->q;
        return CubicSplineKernel::w(std::sqrt(q * q + s * s));
      };
      F.params = &c;
      double r = 0, err = 0;
      gsl_integration_qag(&F, 0, std::sqrt(4 - q * q), 1e-12, 1e-10, 200, GSL_INTEG_GAUSS31, ws.get(), &r, &err);
      f[k] = 2 * r;
    }
  }
};

}  // namespace

double projected_kernel(double q) {
  static const ProjectedTable table;
  if (!(q >= 0 && q < 2)) return 0;  // also NaN
  const double x = q * ProjectedTable::n / 2;
  const int k = std::min(int(x), ProjectedTable::n - 1);
  const double t = x - k;
  return table.f[k] * (1 - t) + table.f[k + 1] * t;
}

const std::array<MapView, 3>& map_views() {
  static const std::array<MapView, 3> v = {{{0, 1, 2, "XY"}, {0, 2, 1, "XZ"}, {1, 2, 0, "YZ"}}};
  return v;
}

std::vector<double> surface_density(const ParticleStore& p, const std::vector<uint32_t>& which,
                                    const std::vector<double>& h, const MapFrame& fr, const MapView& view) {
  const int n = fr.pixels;
  const double pix = fr.side / n, lo_u = fr.centre[view.u] - 0.5 * fr.side, lo_v = fr.centre[view.v] - 0.5 * fr.side;
  std::vector<double> img(size_t(n) * n, 0.0);
  std::vector<std::pair<size_t, double>> stamp;
  for (size_t k = 0; k < which.size(); ++k) {
    const uint32_t i = which[k];
    if (std::fabs(p.pos[i][view.w] - fr.centre[view.w]) > 0.5 * fr.depth) continue;
    const double x = (p.pos[i][view.u] - lo_u) / pix, y = (p.pos[i][view.v] - lo_v) / pix;  // in pixels
    const double hp = h[k] / pix, reach = CubicSplineKernel::support * hp;
    if (x < -reach || y < -reach || x > n + reach || y > n + reach) continue;
    stamp.clear();
    double total = 0;
    if (hp >= 0.5) {
      // A kernel much wider than the frame (a far-flung particle's h) is summed over the
      // frame only, normalised by its continuum integral hp^2 (the projected kernel
      // integrates to 1 in units of h): no stamp larger than the image.
      const bool wide = reach > 4.0 * n;
      auto first = [&](double c) { return wide ? 0 : int(std::floor(c - reach)); };
      auto last = [&](double c) { return wide ? n - 1 : int(std::ceil(c + reach)); };
      for (int jj = first(y); jj <= last(y); ++jj)
        for (int ii = first(x); ii <= last(x); ++ii) {
          const double dx = ii + 0.5 - x, dy = jj + 0.5 - y;
          const double w = projected_kernel(std::sqrt(dx * dx + dy * dy) / hp);
          if (w <= 0) continue;
          total += w;
          if (ii >= 0 && jj >= 0 && ii < n && jj < n) stamp.push_back({size_t(jj) * n + ii, w});
        }
      if (wide) total = hp * hp;
    }
    if (total <= 0) {  // kernel smaller than a pixel: all in the particle's own pixel
      const int ii = int(std::floor(x)), jj = int(std::floor(y));
      if (ii >= 0 && jj >= 0 && ii < n && jj < n) img[size_t(jj) * n + ii] += p.mass[i] / (pix * pix);
      continue;
    }
    for (const auto& [idx, w] : stamp) img[idx] += p.mass[i] * w / total / (pix * pix);
  }
  return img;
}

std::vector<double> adaptive_smoothing(const ParticleStore& p, const std::vector<uint32_t>& which, double neighbours) {
  // The listed particles become the gas of a scratch store, so the simulator's own solver
  // (with its safeguards) finds h with (4 pi/3)(2h)^3 rho = N m. The store holds only the
  // arrays sph_density reads and writes: a whole one took 163 bytes a particle beside the
  // snapshot's store.
  if (which.empty()) return {};
  if (double(which.size()) < neighbours)
    throw InputError("map: fewer particles than the smoothing neighbour number");
  const size_t n = which.size();
  ParticleStore q;
  q.type.assign(n, type_gas);
  q.id.resize(n);
  q.mass.resize(n);
  q.pos.resize(n);
  for (size_t k = 0; k < n; ++k) {
    q.id[k] = k + 1;
    q.mass[k] = p.mass[which[k]];
    q.pos[k] = p.pos[which[k]];
  }
  for (auto* written : {&q.density, &q.smoothing_length, &q.grad_h_omega, &q.velocity_divergence, &q.velocity_curl})
    written->resize(n);
  SphDensityParams prm;
  prm.neighbours = neighbours;
  const std::vector<uint8_t> one_class(n, 0);  // no softening: the tree only finds neighbours
  Octree tree;
  tree.build(q.pos, q.mass, one_class, {0.0}, 8);
  SphState now;
  now.resize(q.size());
  for (auto& v : now.v) v = Vec3::Zero();
  // Starting guesses from the bounding box of each particle's run of N_ngb neighbours in
  // the tree's Morton order (spatially compact runs), so the iteration starts near the
  // answer even for very clustered sets.
  {
    const auto& order = tree.order();
    const size_t half = size_t(neighbours / 2);
    for (size_t k = 0; k < n; ++k) {
      const size_t b = k > half ? k - half : 0, e = std::min(n, b + 2 * half + 1);
      Vec3 lo = Vec3::Constant(HUGE_VAL), hi = Vec3::Constant(-HUGE_VAL);
      for (size_t m = b; m < e; ++m) {
        const Vec3 x(tree.position(uint32_t(m)));
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      // (4 pi / 3) (2h)^3 = volume holding the run, taken as the box's inscribed sphere.
      const double side = std::cbrt(std::max((hi - lo).prod(), 1e-300));
      now.h[order[k]] = 0.25 * side;
    }
  }
  std::vector<uint32_t> all(q.size());
  std::iota(all.begin(), all.end(), 0u);
  sph_density(q, tree, all, prm, Frame{}, now);
  return q.smoothing_length;
}

void MapSettings::declare(Parameters& prm) {
  prm.declare({.section = "Map", .key = "frame", .type = ParamType::real, .default_value = "136",
               .unit = "kpc (physical)", .doc = "side of each square view (the paper: 136 kpc)", .min = 1e-300});
  prm.declare({.section = "Map", .key = "depth", .type = ParamType::real, .default_value = "0", .unit = "kpc (physical)",
               .doc = "depth of the projected slab along the line of sight (0: the frame side)", .min = 0.0});
  prm.declare({.section = "Map", .key = "pixels", .type = ParamType::integer, .default_value = "256",
               .doc = "pixels along each side", .min = 8.0, .max = 16384.0});
  prm.declare({.section = "Map", .key = "species", .type = ParamType::string, .default_value = "auto",
               .doc = "gas, dm (every non-gas type), both, or auto (whichever of the two the snapshot has)",
               .choices = {"auto", "gas", "dm", "both"}});
  prm.declare({.section = "Map", .key = "dm_neighbours", .type = ParamType::real, .default_value = "32",
               .doc = "neighbour number of the dark matter's smoothing lengths", .min = 4.0, .max = 1000.0});
  declare_centre_params(prm, "Map");
}

MapSettings MapSettings::from(const Parameters& prm) {
  MapSettings m;
  m.frame_kpc = prm.real("Map", "frame");
  m.depth_kpc = prm.real("Map", "depth");
  m.pixels = int(prm.integer("Map", "pixels"));
  m.species = prm.string("Map", "species");
  m.dm_neighbours = prm.real("Map", "dm_neighbours");
  return m;
}

std::vector<MapLayer> map_layers(const ParticleStore& p, const std::string& path, std::string species,
                                 double dm_neighbours) {
  const size_t ng = p.count(type_gas);
  if (species == "auto") {
    species = ng == 0 ? "dm" : ng == p.size() ? "gas" : "both";
    if (species != "both")
      log::info(log::format("'%s' has %s particles only: mapping %s", path.c_str(), ng ? "gas" : "non-gas",
                            ng ? "the gas" : "the dark matter"));
  }
  std::vector<MapLayer> layers;
  if (species != "dm") {
    if (ng == 0) throw InputError("'" + path + "' has no gas particles (Map:species " + species + ")");
    MapLayer g{"GAS", {}, {}};
    for (uint32_t i = 0; i < ng; ++i) {
      g.which.push_back(i);
      g.h.push_back(p.smoothing_length[i]);
    }
    layers.push_back(std::move(g));
  }
  if (species != "gas") {
    MapLayer d{"DM", {}, {}};
    for (uint32_t i = uint32_t(ng); i < p.size(); ++i) d.which.push_back(i);
    if (d.which.empty()) throw InputError("'" + path + "' has no dark-matter particles (Map:species " + species + ")");
    d.h = adaptive_smoothing(p, d.which, dm_neighbours);
    layers.push_back(std::move(d));
  }
  return layers;
}

}  // namespace protogal
