#include "engine/measurements.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/json_writer.h"
#include "engine/simulation.h"

namespace hopper {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr size_t kSpaceTimeRing = 2048;    // columns kept for live display
constexpr int kOpenSubrows = 16;           // heights sampled per row for the open fraction
constexpr double kSurfaceMargin_d0 = 3.0;  // contrast rows end this far below the surface

// a sample interval, from the preset or given, must be positive
double checked_interval(double dt) {
  if (!(dt > 0) || !std::isfinite(dt))
    throw ParamError("measurements: sample interval " + std::to_string(dt) +
                     " s; allowed: > 0");
  return dt;
}

}  // namespace

Measurements::Measurements(const Params& p)
    : Measurements(p, static_cast<int>(p.measure.frame_steps), p.run.dt_s) {}

Measurements::Measurements(const Params& p, int samples_per_frame, double sample_interval_s)
    : p_(p),
      d0_(p.d0_cm()),
      sample_dt_(checked_interval(sample_interval_s)),
      frame_dt_(samples_per_frame * sample_interval_s),
      recirculate_(p.run.outflow == Outflow::Recirculate),
      walls_(p),
      boxes_(BoxGrid::over_container(container_width_cm(p), container_height_cm(p),
                                     p.measure.box_d0 * p.d0_cm()),
             samples_per_frame),
      spacetime_(boxes_.grid().rows, kSpaceTimeRing, false),
      probe_h_d0_(p.measure.probe_height_d0),
      jam_(JamSettings{p.measure.jam_time_s, p.measure.jam_speed_cm_s, p.d0_cm()}),
      stagnant_(p.measure.stagnant_speed_cm_s, p.measure.stagnant_window_s, p.d0_cm()),
      clear_jams_(p.measure.clear_jams),
      kick_speed_(p.measure.kick_speed_cm_s),
      kick_radius_d0_(p.measure.kick_radius_d0) {
  const MeasureParams& m = p.measure;
  if (m.window_start_s > 0 && m.window_end_s > 0 && m.window_end_s <= m.window_start_s) {
    std::ostringstream e;
    e << "measure.window_end_s = " << m.window_end_s << " s is not after measure.window_start_s = "
      << m.window_start_s << " s; allowed: end > start (or 0 = automatic)";
    throw ParamError(e.str());
  }
  if (m.fit_fmax_hz > 0 && m.fit_fmin_hz > m.fit_fmax_hz) {
    std::ostringstream e;
    e << "measure.fit_fmin_hz = " << m.fit_fmin_hz << " Hz is above measure.fit_fmax_hz = "
      << m.fit_fmax_hz << " Hz; allowed: fmin <= fmax (0 = automatic)";
    throw ParamError(e.str());
  }
  if (m.contrast_y_max_d0 > 0 && m.contrast_y_max_d0 <= m.contrast_y_min_d0) {
    std::ostringstream e;
    e << "measure.contrast_y_max_d0 = " << m.contrast_y_max_d0
      << " d0 is not above measure.contrast_y_min_d0 = " << m.contrast_y_min_d0
      << " d0; allowed: max > min (or 0 = below the free surface)";
    throw ParamError(e.str());
  }
  const double w = p.particles.polydispersity;
  mean_area_ = 0.25 * kPi * d0_ * d0_ * (1.0 + w * w);
  block_sum_.assign(boxes_.grid().cells(), 0.0);
  column_.resize(static_cast<size_t>(boxes_.grid().rows));
  boxes_.set_probe(probe_h_d0_ * d0_);
  shape_ = walls_.shape_from(p);
  update_open_fraction(shape_);
}

Measurements::~Measurements() = default;

void Measurements::keep_full_spacetime(bool on) {
  SpaceTimePlot fresh(boxes_.grid().rows, kSpaceTimeRing, on);
  for (size_t i = 0; i < spacetime_.ring_size(); ++i)
    fresh.add(spacetime_.ring_column(i), spacetime_.ring_time_s(i));
  spacetime_ = std::move(fresh);
}

void Measurements::set_probe_height_d0(double h) {
  if (!(h >= 0) || !std::isfinite(h))
    throw ParamError("measure.probe_height_d0 = " + std::to_string(h) +
                     ": out of range; allowed: >= 0 d0");
  if (h == probe_h_d0_ && pending_probe_d0_ < 0) return;
  pending_probe_d0_ = h;
  boxes_.set_probe(h * d0_);
}

void Measurements::update_open_fraction(const WallShape& s) {
  const BoxGrid& g = boxes_.grid();
  open_.assign(g.cells(), 0.0f);
  for (int r = 0; r < g.rows; ++r) {
    for (int k = 0; k < kOpenSubrows; ++k) {
      const double y = g.y0_cm + (r + (k + 0.5) / kOpenSubrows) * g.box_cm;
      const double wx = walls_.wall_x(s, y);
      for (int c = 0; c < g.cols; ++c) {
        const double xl = g.x0_cm + c * g.box_cm, xr = xl + g.box_cm;
        const double overlap = std::max(0.0, std::min(xr, wx) - std::max(xl, -wx));
        open_[static_cast<size_t>(r) * g.cols + c] +=
            static_cast<float>(overlap / g.box_cm / kOpenSubrows);
      }
    }
  }
  row_open_.assign(static_cast<size_t>(g.rows), 0.0f);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c)
      row_open_[static_cast<size_t>(r)] += open_[static_cast<size_t>(r) * g.cols + c];
  shape_ = s;
  have_shape_ = true;
}

double Measurements::packing_per_count() const {
  const double b = boxes_.grid().box_cm;
  return mean_area_ / (b * b);
}

void Measurements::observe(const Simulation& sim) {
  const MeasureParams& m = sim.params().measure;
  // the simulation's live measure.probe_height_d0 moves the probe when it
  // changes, so that a direct set_probe_height_d0() is not undone
  if (m.probe_height_d0 != seen_probe_d0_) {
    if (seen_probe_d0_ >= 0 || m.probe_height_d0 != probe_h_d0_)
      set_probe_height_d0(m.probe_height_d0);
    seen_probe_d0_ = m.probe_height_d0;
  }
  clear_jams_ = m.clear_jams;
  kick_speed_ = m.kick_speed_cm_s;
  kick_radius_d0_ = m.kick_radius_d0;
  const Grains& g = sim.grains();
  MeasureSample s;
  s.x = g.x.data();
  s.y = g.y.data();
  s.vx = g.vx.data();
  s.vy = g.vy.data();
  s.d = g.d.data();
  s.m = g.m.data();
  s.id = g.id.data();
  s.n = g.size();
  s.time_s = sim.time_s();
  s.passed = sim.passed();
  s.in_hopper = sim.in_hopper();
  const WallGrains& w = sim.walls();
  s.wall_x = w.x.data();
  s.wall_y = w.y.data();
  s.wall_d = w.d.data();
  s.wall_n = w.size();
  s.shape = &sim.wall_shape();
  add_sample(s);
}

int64_t Measurements::advance(Simulation& sim, int64_t max_steps) {
  if (max_steps <= 0) return 0;
  const int64_t room = std::min<int64_t>(max_steps, samples_before_frame());
  if (room < 2) {
    sim.step();
    observe(sim);
    return 1;
  }
  if (boxes_.parts() != sim.threads()) set_sample_parts(sim.threads());
  const Simulation::Sampler sample = [this](int part, const double* x, const double* y,
                                            size_t n) { boxes_.add_part(part, x, y, n); };
  const int64_t done = sim.run_batch(room, sample);
  count_samples(static_cast<int>(done));
  return done;
}

void Measurements::add_sample(const MeasureSample& s) {
  if (boxes_.add_sample(s.x, s.y, s.n)) finish_frame(s);
}

void Measurements::finish_frame(const MeasureSample& s) {
  const BoxGrid& g = boxes_.grid();
  const std::vector<float>& f = boxes_.frame();
  const double t = s.time_s;
  frame_t_.push_back(t);
  in_hopper_ = s.in_hopper >= 0 ? s.in_hopper : static_cast<int64_t>(s.n);

  if (s.shape && (!have_shape_ || s.shape->theta_deg != shape_.theta_deg ||
                  s.shape->outlet_cm != shape_.outlet_cm))
    update_open_fraction(*s.shape);
  const WallShape& shape = s.shape ? *s.shape : shape_;

  // block sums for the mean field
  for (size_t k = 0; k < f.size(); ++k) block_sum_[k] += f[k];
  if (block_frames_ == 0) open_t0_ = t;
  if (++block_frames_ == kMeanBlockFrames) {
    blocks_.insert(blocks_.end(), block_sum_.begin(), block_sum_.end());
    block_t0_.push_back(open_t0_);
    block_t1_.push_back(t);
    std::fill(block_sum_.begin(), block_sum_.end(), 0.0);
    block_frames_ = 0;
  }

  // space–time column and full-width rows
  const size_t C = static_cast<size_t>(g.cols);
  for (int r = 0; r < g.rows; ++r) {
    const float* row = f.data() + static_cast<size_t>(r) * C;
    column_[static_cast<size_t>(r)] = row[g.axis_col];
    float sum = 0;
    for (size_t c = 0; c < C; ++c) sum += row[c];
    rows_.push_back(sum);
  }
  spacetime_.add(column_.data(), t);
  surface_.push_back(static_cast<float>(hopper::free_surface_cm(
      rows_.data() + rows_.size() - static_cast<size_t>(g.rows), row_open_.data(), g.rows,
      g.box_cm, g.y0_cm, packing_per_count())));

  // the probe; a requested move starts its new series at the next frame
  probe_.push_back(boxes_.probe_count());
  probe_y_.push_back(static_cast<float>(boxes_.probe_frame_y_cm() / d0_));
  if (pending_probe_d0_ >= 0) {
    probe_h_d0_ = pending_probe_d0_;
    pending_probe_d0_ = -1;
    probe_since_ = probe_.size();
    ++probe_moves_;
  }

  // energy, rms speed, mean grain size and mass of the grains present
  const double m0 = p_.particles.density_g_cm3 * kPi / 6.0 * d0_ * d0_ * d0_;
  double ke2 = 0, mass = 0, area = 0;
  for (size_t i = 0; i < s.n; ++i) {
    const double mi = s.m ? s.m[i] : m0;
    ke2 += mi * (s.vx[i] * s.vx[i] + s.vy[i] * s.vy[i]);
    mass += mi;
    if (s.d) area += s.d[i] * s.d[i];
  }
  rms_speed_ = mass > 0 ? std::sqrt(ke2 / mass) : 0.0;
  if (s.d && s.n > 0) mean_area_ = 0.25 * kPi * area / static_cast<double>(s.n);
  if (mean_mass_ == 0 && s.n > 0) mean_mass_ = mass / static_cast<double>(s.n);
  discharge_.add(t, s.passed, in_hopper_, 0.5 * ke2);

  stagnant_.update(t, s.x, s.y, s.vx, s.vy, s.d, s.id, s.n);
  if (s.wall_n > 0) {
    wall_x_.assign(s.wall_x, s.wall_x + s.wall_n);
    wall_y_.assign(s.wall_y, s.wall_y + s.wall_n);
    wall_d_.assign(s.wall_d, s.wall_d + s.wall_n);
  }
  jam_.update(t, s.passed, in_hopper_, rms_speed_, shape.gate > 0, shape.outlet_cm, s.x, s.y,
              s.d, s.id, s.n);

  for (auto& l : listeners_) l(*this);
}

int64_t Measurements::clear_jam(Simulation& sim) {
  if (!clear_jams_ || !jam_.wants_kick()) return 0;
  // by default the arch (it spans the gap) and the grains resting on it
  const double r = kick_radius_d0_ > 0 ? kick_radius_d0_ * d0_
                                       : 0.5 * sim.wall_shape().outlet_cm + 3.0 * d0_;
  int64_t k = sim.kick_near_outlet(r, kick_speed_);
  jam_.kicked(sim.time_s());
  return k;
}

Measurements::MeanField Measurements::mean_field() const {
  MeanField mf;
  const size_t cells = block_sum_.size();
  mf.counts.assign(cells, 0.0);
  const TimeWindow w = window();
  auto add_block = [&](size_t b) {
    const double* s = blocks_.data() + b * cells;
    for (size_t k = 0; k < cells; ++k) mf.counts[k] += s[k];
    if (mf.frames == 0) mf.t0_s = block_t0_[b];
    mf.t1_s = block_t1_[b];
    mf.frames += kMeanBlockFrames;
  };
  for (size_t b = 0; b < block_t0_.size(); ++b)
    if (block_t0_[b] >= w.t0_s && block_t1_[b] <= w.t1_s) add_block(b);
  if (mf.frames == 0) {
    // a short run: every frame
    for (size_t b = 0; b < block_t0_.size(); ++b) add_block(b);
    for (size_t k = 0; k < cells; ++k) mf.counts[k] += block_sum_[k];
    if (block_frames_ > 0) {
      if (mf.frames == 0) mf.t0_s = open_t0_;
      mf.t1_s = frame_time_s();
      mf.frames += block_frames_;
    }
  }
  if (mf.frames > 0)
    for (double& v : mf.counts) v /= static_cast<double>(mf.frames);
  return mf;
}

TimeWindow Measurements::window() const {
  return discharge_.steady_window(recirculate_, p_.measure.window_start_s, p_.measure.window_end_s);
}

void Measurements::window_frames(size_t& f0, size_t& f1) const {
  const TimeWindow w = window();
  f0 = static_cast<size_t>(std::lower_bound(frame_t_.begin(), frame_t_.end(), w.t0_s) - frame_t_.begin());
  f1 = static_cast<size_t>(std::upper_bound(frame_t_.begin(), frame_t_.end(), w.t1_s) - frame_t_.begin());
  if (f1 < f0) f1 = f0;
}

Spectrum Measurements::spectrum() const {
  size_t f0, f1;
  window_frames(f0, f1);
  f0 = std::max(f0, probe_since_);
  if (f1 < f0) f1 = f0;
  if (!analyzer_) analyzer_ = std::make_unique<SpectrumAnalyzer>();
  SpectrumOptions o;
  o.segments = static_cast<int>(p_.measure.spectrum_segments);
  o.hann = p_.measure.spectrum_hann;
  o.fit_fmin_hz = p_.measure.fit_fmin_hz;
  o.fit_fmax_hz = p_.measure.fit_fmax_hz;
  return analyzer_->compute(probe_.data() + f0, f1 - f0, frame_dt_, o);
}

RateFit Measurements::flow_rate() const { return discharge_.rate(window()); }

ContrastResult Measurements::contrast() const {
  size_t f0, f1;
  window_frames(f0, f1);
  ContrastOptions o;
  o.window_frames = static_cast<int>(p_.measure.contrast_frames);
  o.y_min_cm = p_.measure.contrast_y_min_d0 * d0_;
  o.y_max_cm = p_.measure.contrast_y_max_d0 * d0_;
  o.margin_cm = kSurfaceMargin_d0 * d0_;
  const BoxGrid& g = boxes_.grid();
  // sites of a hexagonal close packing of d0 disks in each row's open area
  const double per_box = g.box_cm * g.box_cm / (0.5 * std::sqrt(3.0) * d0_ * d0_);
  std::vector<float> capacity(row_open_.size());
  for (size_t r = 0; r < capacity.size(); ++r)
    capacity[r] = static_cast<float>(row_open_[r] * per_box);
  return density_contrast(rows_.data(), surface_.data(), f0, f1, g.rows, g.box_cm, g.y0_cm, o,
                          capacity.data());
}

StagnantSummary Measurements::stagnant() const {
  return stagnant_.summarize(wall_x_.data(), wall_y_.data(), wall_d_.data(), wall_x_.size());
}

int64_t Measurements::remaining() const {
  return jam_.stopped_once() ? jam_.remaining_at_stop() : in_hopper_;
}

void Measurements::write_summary(JsonWriter& j) const {
  const BoxGrid& g = boxes_.grid();
  const TimeWindow w = window();
  size_t f0, f1;
  window_frames(f0, f1);

  j.begin_object("window");
  j.value("start_s", w.t0_s);
  j.value("end_s", w.t1_s);
  j.value("automatic_start", w.automatic_start);
  j.value("automatic_end", w.automatic_end);
  j.value("frames", static_cast<int64_t>(f1 - f0));
  j.value("rule", recirculate_ ? "from 10% of the run's outflow (and the fill at rest) to the end"
                               : "from 10% (and the fill at rest) to 90% of the run's outflow");
  j.end_object();

  j.begin_object("density");
  j.value("box_d0", g.box_cm / d0_);
  j.value("box_cm", g.box_cm);
  j.value("columns", g.cols);
  j.value("rows", g.rows);
  j.value("axis_column", g.axis_col);
  j.value("x0_cm", g.x0_cm);
  j.value("y0_cm", g.y0_cm);
  j.value("samples_per_frame", samples_per_frame());
  j.value("frame_interval_s", frame_dt_);
  j.value("frames", frames());
  j.value("mean_grain_area_cm2", mean_area_);
  j.value("packing_per_count", packing_per_count());
  {
    const MeanField mf = mean_field();
    j.value("mean_field_frames", mf.frames);
    j.value("mean_field_start_s", mf.t0_s);
    j.value("mean_field_end_s", mf.t1_s);
  }
  j.end_object();

  Spectrum sp = spectrum();
  {
    j.begin_object("probe");
    j.value("height_d0", probe_h_d0_);
    j.value("box_d0", g.box_cm / d0_);
    j.value("moves", probe_moves_);
    const size_t a = std::max(f0, probe_since_);
    double s1 = 0, s2 = 0;
    int64_t n = 0;
    for (size_t i = a; i < f1 && i < probe_.size(); ++i, ++n) {
      s1 += probe_[i];
      s2 += probe_[i] * probe_[i];
    }
    const double mean = n > 0 ? s1 / n : 0;
    const double sd = n > 1 ? std::sqrt(std::max(0.0, (s2 - n * mean * mean) / (n - 1))) : 0;
    j.value("frames", n);
    j.value("mean_count", mean);
    j.value("sd_count", sd);
    j.value("mean_packing_fraction", mean * packing_per_count());
    j.end_object();
  }

  j.begin_object("spectrum");
  j.value("alpha", sp.fit.ok ? sp.fit.alpha : NAN);
  j.value("alpha_err", sp.fit.ok ? sp.fit.alpha_err : NAN);
  j.value("fit_ok", sp.fit.ok);
  if (!sp.fit.ok) j.value("why", sp.fit.why);
  j.value("fit_fmin_hz", sp.fit.fmin_hz);
  j.value("fit_fmax_hz", sp.fit.fmax_hz);
  j.value("fit_decades", sp.fit.decades);
  j.value("fit_bins", sp.fit.bins);
  j.value("fit_band_requested_fmin_hz", p_.measure.fit_fmin_hz);
  j.value("fit_band_requested_fmax_hz", p_.measure.fit_fmax_hz);
  j.value("segments", sp.segments);
  j.value("segment_length", static_cast<int64_t>(sp.segment_length));
  j.value("samples_used", static_cast<int64_t>(sp.samples_used));
  j.value("hann", sp.hann);
  j.value("df_hz", sp.df_hz);
  j.value("nyquist_hz", sp.nyquist_hz);
  j.value("probe_mean_count", sp.series_mean);
  j.value("probe_variance", sp.series_variance);
  j.end_object();

  const RateFit r = flow_rate();
  j.begin_object("discharge");
  j.value("flow_rate_per_s", r.rate_per_s);
  j.value("flow_rate_err_per_s", r.err_per_s);
  j.value("flow_rate_poisson_err_per_s", r.poisson_err_per_s);
  j.value("flow_rate_g_per_s", r.rate_per_s * mean_mass_);
  j.value("mean_grain_mass_g", mean_mass_);
  j.value("fit_start_s", r.t0_s);
  j.value("fit_end_s", r.t1_s);
  j.value("fit_points", r.points);
  j.value("error_blocks", r.blocks);
  j.value("grains_in_window", r.grains);
  j.end_object();

  j.begin_object("jam");
  j.value("state", to_string(jam_.state()));
  j.value("jams", static_cast<int64_t>(jam_.jams().size()));
  j.value("kicks", jam_.kicks());
  j.value("clear_jams", clear_jams_);
  j.value("jam_time_s", p_.measure.jam_time_s);
  j.value("rest_speed_cm_s", p_.measure.jam_speed_cm_s);
  j.value("stopped", jam_.stopped_once());
  if (jam_.stopped_once()) {
    j.value("first_stop_detected_s", jam_.stop_time_s());
    j.value("first_stop_last_out_s", jam_.stop_last_out_s());
  } else {
    j.null("first_stop_detected_s");
    j.null("first_stop_last_out_s");
  }
  if (!jam_.jams().empty()) {
    const JamEvent& e = jam_.jams().front();
    j.value("first_jam_s", e.t_last_out_s);
    j.value("first_arch_grains", static_cast<int64_t>(e.arch_ids.size()));
    j.value("first_arch_top_d0", e.arch_top_cm / d0_);
  }
  j.end_object();

  {
    const auto& av = jam_.avalanches();
    j.begin_object("avalanches");
    j.value("count", static_cast<int64_t>(av.size()));
    if (!av.empty()) {
      std::vector<int64_t> s;
      for (const auto& a : av) s.push_back(a.grains);
      std::sort(s.begin(), s.end());
      double mean = 0;
      for (int64_t v : s) mean += static_cast<double>(v);
      mean /= static_cast<double>(s.size());
      j.value("mean_grains", mean);
      j.value("median_grains", static_cast<double>(s[s.size() / 2]));
      j.value("min_grains", s.front());
      j.value("max_grains", s.back());
    }
    j.end_object();
  }

  const StagnantSummary st = stagnant();
  j.begin_object("stagnant");
  j.value("speed_cm_s", stagnant_.speed_cm_s());
  j.value("window_s", stagnant_.window_s());
  j.value("contact_gap_d0", stagnant_.contact_gap_cm() / d0_);
  j.value("grains", st.grains);
  j.value("stagnant", st.stagnant);
  j.value("near_walls", st.near_walls);
  j.value("in_wall_zones", st.in_wall_zones);
  j.value("zone_left", st.zone_left);
  j.value("zone_right", st.zone_right);
  j.end_object();

  const ContrastResult c = contrast();
  j.begin_object("contrast");
  j.value("value", c.ok ? c.contrast : NAN);
  j.value("poisson", c.ok ? c.poisson : NAN);
  j.value("binomial", c.ok ? c.binomial : NAN);
  j.value("excess", c.ok ? c.excess : NAN);
  j.value("ratio", c.ok ? c.ratio : NAN);
  if (!c.ok) j.value("why", c.why);
  j.value("rows", c.rows);
  j.value("y_min_d0", c.y_min_cm / d0_);
  j.value("y_max_d0", c.y_max_cm / d0_);
  j.value("automatic_top", c.automatic_top);
  j.value("surface_margin_d0", kSurfaceMargin_d0);
  j.value("frames", c.frames);
  j.value("window_frames", c.window_frames);
  j.end_object();

  j.value("remaining", remaining());
  j.value("in_hopper", in_hopper_);
}

}  // namespace hopper
