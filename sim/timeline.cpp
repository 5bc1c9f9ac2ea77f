#include "timeline.hpp"

#include <algorithm>
#include <cmath>

#include "csv.hpp"
#include "error.hpp"
#include "log.hpp"
#include "timestep/timestep.hpp"

namespace protogal {

namespace {

std::vector<double> read_output_list(const std::string& path) {
  std::vector<double> t;
  for (const NumberRow& r : read_number_rows(path, "Output:output_list")) {
    if (r.values.size() != 1)
      throw InputError("'" + path + "':" + std::to_string(r.line) + ": expected one time (or redshift) per line");
    t.push_back(r.values[0]);
  }
  return t;
}

}  // namespace

void TimeLine::declare(Parameters& p) {
  p.declare({.section = "TimeIntegration", .key = "time_begin", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "simulation time of the initial conditions"});
  p.declare({.section = "TimeIntegration", .key = "time_end", .type = ParamType::real, .unit = "internal time",
             .doc = "time at which the run stops (a final snapshot is written there)"});
  p.declare({.section = "Output", .key = "delta_time", .type = ParamType::real, .default_value = "0",
             .unit = "internal time", .doc = "interval between snapshots (0: only the first and last)", .min = 0.0});
  p.declare({.section = "Output", .key = "output_list", .type = ParamType::string, .default_value = "",
             .doc = "text file of output times, one per line ('#' comments); used with or instead of delta_time"});
}

TimeLine::TimeLine(std::optional<Background> background, const std::array<double, num_types>& softening,
                   const std::array<double, num_types>& cap)
    : background_(std::move(background)), softening_(softening), cap_(cap) {}

void TimeLine::plan(const Parameters& params, double t_begin) {
  const bool comoving = this->comoving();
  double t_end = params.real("TimeIntegration", "time_end");
  if (comoving) {
    if (!(t_end > 0))
      throw InputError(log::format("TimeIntegration:time_end (%g) is the final scale factor in comoving runs and must "
                                   "be > 0", t_end));
    t_end = std::log(t_end);
  }
  if (!(t_end > t_begin))
    throw InputError(comoving ? log::format("TimeIntegration:time_end (a = %g) must be later than the start (a = %g)",
                                            std::exp(t_end), std::exp(t_begin))
                              : log::format("TimeIntegration:time_end (%g) must be later than time_begin (%g)", t_end,
                                            t_begin));
  // The end itself is always written, so an output listed there (z = 0 of a run to a = 1) is no extra.
  const double end_tolerance = 1e-12 * std::max(1.0, std::fabs(t_end));
  auto before_end = [&](double t) { return t < t_end - end_tolerance; };
  std::vector<double> outputs;
  const double dt_out = params.real("Output", "delta_time");
  if (dt_out > 0)
    for (long k = 1; before_end(t_begin + k * dt_out); ++k) outputs.push_back(t_begin + k * dt_out);
  const std::string list = params.string("Output", "output_list");
  if (!list.empty()) {
    for (double v : read_output_list(list)) {
      // Comoving runs list redshifts, one a line.
      if (comoving && !(v > -1)) throw InputError(log::format("'%s': redshift %g is not > -1", list.c_str(), v));
      const double t = comoving ? -std::log1p(v) : v;
      if (t > t_begin && before_end(t)) outputs.push_back(t);
      else if (!(t > t_begin) || t > t_end + end_tolerance)
        log::warn(log::format("output %s %g in '%s' is outside the run; ignored", comoving ? "redshift" : "time", v,
                              list.c_str()));
    }
  }
  std::sort(outputs.begin(), outputs.end());
  sync_times_ = {t_begin};
  for (double t : outputs)
    if (t - sync_times_.back() > 1e-12 * std::max(1.0, std::fabs(t))) sync_times_.push_back(t);
  if (t_end - sync_times_.back() <= end_tolerance) sync_times_.back() = t_end;
  else sync_times_.push_back(t_end);
  pos_ = Position{};
}

void TimeLine::restore(std::vector<double> sync_times, const Position& position) {
  sync_times_ = std::move(sync_times);
  pos_ = position;
  integrals_.clear();
  recent_integrals_.fill({-1, nullptr});
}

void TimeLine::begin_segment(double max_step) {
  const double len = sync_times_[pos_.segment + 1] - sync_times_[pos_.segment];
  pos_.top_steps = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(len / max_step * (1 - 1e-12))));
  pos_.dt_top = len / double(pos_.top_steps);
  pos_.tick = 0;
  integrals_.clear();
  recent_integrals_.fill({-1, nullptr});
}

double TimeLine::tick_length() const { return std::ldexp(pos_.dt_top, -kMaxBin); }

bool TimeLine::segment_done() const { return pos_.tick == pos_.top_steps * bin_ticks(0); }

bool TimeLine::next_segment(double max_step) {
  ++pos_.segment;
  if (pos_.segment + 1 >= int(sync_times_.size())) return false;
  begin_segment(max_step);
  return true;
}

double TimeLine::time() const {
  if (pos_.segment + 1 >= int(sync_times_.size())) return sync_times_.back();
  const double t0 = sync_times_[pos_.segment];
  if (segment_done()) return sync_times_[pos_.segment + 1];
  return t0 + double(pos_.tick) * tick_length();
}

double TimeLine::scale_factor() const { return comoving() ? std::exp(time()) : 1.0; }

Frame TimeLine::frame() const {
  Frame f;
  f.softening = softening_;
  if (!comoving()) return f;
  f.comoving = true;
  f.a = scale_factor();
  f.hubble = background_->hubble(f.a);
  for (int t = 0; t < num_types; ++t)
    if (cap_[t] > 0) f.softening[t] = std::min(f.softening[t], cap_[t] / f.a);
  return f;
}

const TimeLine::Integrals& TimeLine::integrals_to(double tick) {
  const auto key = static_cast<int64_t>(2 * tick);
  // Look-ups repeat a few keys (each time bin's step boundaries) thousands of times per
  // step: a small direct-mapped memo in front of the map (whose elements never move).
  auto& recent = recent_integrals_[static_cast<uint64_t>(key) % recent_integrals_.size()];
  if (recent.second && recent.first == key) return *recent.second;
  auto it = integrals_.find(key);
  if (it == integrals_.end()) {
    const double t0 = sync_times_[pos_.segment], t = t0 + tick * tick_length();
    const Background& bg = *background_;
    it = integrals_.emplace(key, Integrals{bg.drift_factor(t0, t), bg.gravity_kick_factor(t0, t),
                                           bg.hydro_kick_factor(t0, t)}).first;
  }
  recent = {key, &it->second};
  return it->second;
}

double TimeLine::drift_factor(int64_t t0, int64_t t1) {
  if (!comoving()) return double(t1 - t0) * tick_length();
  return integrals_to(double(t1)).drift - integrals_to(double(t0)).drift;
}

KickFactors TimeLine::kick_factors(double tick0, double tick1) {
  if (!comoving()) {
    const double dt = (tick1 - tick0) * tick_length();
    return {dt, dt};
  }
  const Integrals &a = integrals_to(tick0), &b = integrals_to(tick1);
  return {b.gravity - a.gravity, b.hydro - a.hydro};
}

std::string TimeLine::when(double t) const {
  return comoving() ? log::format("z = %.4g", std::exp(-t) - 1) : log::format("t = %.6g", t);
}

std::string TimeLine::span(double t) const {
  return when(t) + " -> " + (comoving() ? log::format("%.4g", std::exp(-sync_times_.back()) - 1)
                                        : log::format("%.6g", sync_times_.back()));
}

double TimeLine::fraction_done(double t) const {
  auto clock = [&](double x) { return comoving() ? std::exp(x) : x; };
  const double t0 = clock(sync_times_.front()), t1 = clock(sync_times_.back());
  return (clock(t) - t0) / (t1 - t0);
}

double TimeLine::file_velocity_divisor() const { return comoving() ? std::pow(scale_factor(), 1.5) : 1.0; }

}  // namespace protogal
