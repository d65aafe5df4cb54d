// Measurements: everything the paper measures, fed by the simulation every
// step (observe) or by raw frames of grain data (add_sample), and read alike
// by the headless commands, the LAMMPS dump importer and the live panels.
//
// Per sample only the density boxes run (one pass over the centres, no
// allocation). Each time they close a frame, the frame-rate observers run:
// the space–time column, the full-width row counts and free surface (for the
// contrast), the probe value, the discharge point, the stagnant tracker and
// the jam detector. The spectrum, the flow rate, the contrast and the
// stagnant zones are computed when asked, over the analysis window: the
// user's measure.window_start_s/end_s, or the steady part of the outflow
// (discharge.h). So a live display can ask as often as it draws, and a
// headless run asks once at the end.
//
// Units: counts are mean numbers of grain centres per box over a frame; the
// packing fraction estimate is count × mean grain area / box area; times are
// those of a frame's last sample.
//
// One thread owns a Measurements: the accessors that compute (spectrum())
// reuse cached FFTW plans and are not to be called concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "engine/contrast.h"
#include "engine/density_boxes.h"
#include "engine/discharge.h"
#include "engine/hopper_walls.h"
#include "engine/jam.h"
#include "engine/params.h"
#include "engine/spectrum.h"
#include "engine/stagnant.h"

namespace hopper {

class JsonWriter;
class Simulation;

// One sample of the grains, as raw arrays (cm, cm/s, g). Optional arrays may
// be null: diameters default to d0, masses to a d0 grain's, ids to slots.
struct MeasureSample {
  const double* x = nullptr;
  const double* y = nullptr;
  const double* vx = nullptr;
  const double* vy = nullptr;
  const double* d = nullptr;
  const double* m = nullptr;
  const uint32_t* id = nullptr;
  size_t n = 0;
  double time_s = 0;
  int64_t passed = 0;           // grains through the outlet so far
  int64_t in_hopper = -1;       // -1: n
  // wall grains, for the stagnant zones (optional)
  const double* wall_x = nullptr;
  const double* wall_y = nullptr;
  const double* wall_d = nullptr;
  size_t wall_n = 0;
  const WallShape* shape = nullptr;   // current geometry; null = the preset's
};

class Measurements {
 public:
  // fed by observe(): one sample per step of p.run.dt_s, measure.frame_steps
  // samples per frame. Throws ParamError on inconsistent measure.* settings.
  explicit Measurements(const Params& p);
  // fed by add_sample(): samples `sample_interval_s` apart (a LAMMPS dump:
  // one sample per frame at the dump interval)
  Measurements(const Params& p, int samples_per_frame, double sample_interval_s);
  ~Measurements();

  // the per-step entry: reads the live measure.* settings (probe height,
  // jam clearing) from the simulation's parameters
  void observe(const Simulation& sim);
  void add_sample(const MeasureSample& s);
  // Steps observed in parts (Simulation::run_batch's sampler, several
  // threads at once): sample_part() counts some of a step's centres, by
  // part (0 <= part < the parts given to set_sample_parts()), and
  // count_samples(k) then counts the k steps so sampled. Such steps must
  // not close a frame (k <= samples_before_frame()): the step that closes
  // it comes by observe(), which also reads the live settings. The frames
  // are the same bits as observe() at every step gives.
  void set_sample_parts(int parts) { boxes_.set_parts(parts); }
  void sample_part(int part, const double* x_cm, const double* y_cm, size_t n) {
    boxes_.add_part(part, x_cm, y_cm, n);
  }
  void count_samples(int k) { boxes_.count_samples(k); }
  int samples_before_frame() const { return boxes_.samples_before_close(); }
  // Steps `sim` up to max_steps steps (at least one, for max_steps > 0),
  // each observed as observe() after it would: the steps before a frame's
  // close in batches (Simulation::run_batch) whose threads sample their own
  // grains, the step that closes it by observe(). The same bits, in the
  // simulation and here, as step() and observe() one by one. Returns the
  // steps taken; a caller's clear_jam() after each call is as after every
  // step (the jam detector moves only when a frame closes). Not for a
  // simulation with an observer that feeds this same Measurements (its
  // steps would count twice).
  int64_t advance(Simulation& sim, int64_t max_steps);

  // the kick, when a jam waits for it and measure.clear_jams is on; returns
  // the grains kicked (0: nothing to do)
  int64_t clear_jam(Simulation& sim);

  // live settings
  void set_probe_height_d0(double h_d0);
  void set_clear_jams(bool on) { clear_jams_ = on; }
  // keep every space–time column (headless); the ring is always kept
  void keep_full_spacetime(bool on);

  // called after each frame is closed
  using FrameListener = std::function<void(const Measurements&)>;
  void on_frame(FrameListener f) { listeners_.push_back(std::move(f)); }

  // --- the density field
  const BoxGrid& grid() const { return boxes_.grid(); }
  const DensityBoxes& boxes() const { return boxes_; }
  int samples_per_frame() const { return boxes_.samples_per_frame(); }
  double frame_interval_s() const { return frame_dt_; }
  int64_t frames() const { return boxes_.frames(); }
  const std::vector<float>& frame() const { return boxes_.frame(); }   // last frame
  double frame_time_s() const { return frame_t_.empty() ? 0.0 : frame_t_.back(); }
  const std::vector<double>& frame_times_s() const { return frame_t_; }
  // packing fraction per unit count: mean grain area / box area
  double packing_per_count() const;
  double mean_grain_area_cm2() const { return mean_area_; }
  // fraction of each box inside the walls' centre lines, for the current shape
  const std::vector<float>& open_fraction() const { return open_; }
  // mean count per box over the analysis window, in whole blocks of
  // kMeanBlockFrames frames (all frames when no whole block fits in it)
  struct MeanField {
    std::vector<double> counts;
    int64_t frames = 0;
    double t0_s = 0, t1_s = 0;   // first and last frame in it
  };
  MeanField mean_field() const;
  static constexpr int kMeanBlockFrames = 32;

  // --- the space–time plot and the row counts
  const SpaceTimePlot& spacetime() const { return spacetime_; }
  // frames × rows, the count of centres in each full-width row
  const std::vector<float>& row_counts() const { return rows_; }
  // per frame, the top of the dense material (contrast.h)
  const std::vector<float>& free_surface_cm() const { return surface_; }

  // --- the probe
  double probe_height_d0() const { return probe_h_d0_; }
  const std::vector<double>& probe_series() const { return probe_; }       // mean count
  const std::vector<float>& probe_heights_d0() const { return probe_y_; }  // per frame
  size_t probe_since() const { return probe_since_; }   // first frame at the current height
  int probe_moves() const { return probe_moves_; }

  // --- derived figures, over the analysis window
  TimeWindow window() const;
  // frames [f0, f1) inside the window
  void window_frames(size_t& f0, size_t& f1) const;
  Spectrum spectrum() const;
  const Discharge& discharge() const { return discharge_; }
  RateFit flow_rate() const;
  double mean_grain_mass_g() const { return mean_mass_; }
  ContrastResult contrast() const;
  const JamDetector& jam() const { return jam_; }
  const StagnantTracker& stagnant_tracker() const { return stagnant_; }
  StagnantSummary stagnant() const;
  // grains in the hopper when the outflow first stopped, or now
  int64_t remaining() const;
  int64_t in_hopper() const { return in_hopper_; }
  double rms_speed_cm_s() const { return rms_speed_; }

  // the figures and the choices behind them, as members of the JSON object
  // being written
  void write_summary(JsonWriter& j) const;

  const Params& params() const { return p_; }

 private:
  void finish_frame(const MeasureSample& s);
  void update_open_fraction(const WallShape& shape);

  Params p_;
  double d0_;
  double sample_dt_, frame_dt_;
  bool recirculate_;
  HopperWalls walls_;
  WallShape shape_;
  bool have_shape_ = false;
  DensityBoxes boxes_;
  SpaceTimePlot spacetime_;
  std::vector<float> open_, row_open_;   // per box; per row, in boxes
  // sums of frames, block by block (the mean field over any window, at
  // block resolution, without keeping every frame)
  std::vector<double> block_sum_, blocks_;
  int block_frames_ = 0;
  std::vector<double> block_t0_, block_t1_;
  double open_t0_ = 0;
  std::vector<double> frame_t_;
  std::vector<float> rows_, surface_, column_;
  std::vector<double> probe_;
  std::vector<float> probe_y_;
  size_t probe_since_ = 0;
  int probe_moves_ = 0;
  double probe_h_d0_;
  double pending_probe_d0_ = -1;
  double seen_probe_d0_ = -1;     // the simulation's setting at the last observe()
  Discharge discharge_;
  JamDetector jam_;
  StagnantTracker stagnant_;
  bool clear_jams_;
  double kick_speed_, kick_radius_d0_;
  double mean_area_, mean_mass_ = 0;
  int64_t in_hopper_ = 0;
  double rms_speed_ = 0;
  // the last frame's walls (copied: the sample's arrays do not outlive it)
  std::vector<double> wall_x_, wall_y_, wall_d_;
  mutable std::unique_ptr<SpectrumAnalyzer> analyzer_;
  std::vector<FrameListener> listeners_;
};

}  // namespace hopper
