// Params: every physical and run parameter of a hopper simulation.
//
// What the user sets lives here; what evolves lives in State (state.h). Every
// field is reachable by the dotted name it has in a TOML preset
// ("contact.mu", "hopper.theta_deg"), through one table (param_table.h) that
// the preset reader, the `--set` option, the live commands, the validation
// and the generated reference docs/presets.md all share. Units are CGS and
// are part of each name (_cm, _s, _hz, _g_s2, _deg) or of its comment; lengths
// given in units of the mean grain diameter d0 end in _d0.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace hopper {

// what happens to a grain that falls out of the outlet
enum class Outflow { Discharge, Recirculate };

struct ParticleParams {
  int64_t count = 1500;               // N, flowing grains
  double diameter_cm = 0.1;           // d0, the mean diameter
  double polydispersity = 0.1;        // w/d0: Gaussian width, truncated at ±3w, d ≥ 0.5 d0
  double density_g_cm3 = 2.5;         // ρ, mass m = ρ·(π/6)·d³ (spheres)
  int64_t seed = 1;                   // placement, sizes, wall roughness, re-insertion
  double fill_factor = 3.0;           // initial region height / dense packing height
};

struct ContactParams {
  double Y_g_s2 = 1.0e6;              // Y, normal stiffness (eq. 1a)
  double gamma_hz = 500.0;            // γ, normal damping, 1/s (eq. 1b)
  double gamma_s_hz = 250.0;          // γ_s, tangential damping, 1/s (eqs. 2a, 2c)
  double k_s_g_s2 = 1000.0;           // k_s, tangential spring stiffness (eq. 2b)
  double mu = 0.5;                    // μ, Coulomb friction coefficient
  bool rotation = false;              // integrate angular velocity (paper: off)
  bool clamp_normal = true;           // F_n ≥ 0: no attraction at the end of a contact
};

struct HopperParams {
  double theta_deg = 30.0;            // θ, full opening angle between the walls (10..180)
  double outlet_d0 = 8.0;             // D, free gap between the innermost wall grains
  double roughness = 0.5;             // r, small wall grains have diameter d_w·(1−r)
  double wall_d0 = 1.0;               // d_w, large wall grain diameter
  double width_d0 = 0.0;              // W, container width; 0 = sized from N
  double height_d0 = 0.0;             // H, container height; 0 = sized from N
  bool gate_closed = false;           // a row of wall grains across the outlet
};

struct RunParams {
  double dt_s = 3.3e-6;               // Δt
  double gravity_cm_s2 = 1000.0;      // g, pointing to −y
  Outflow outflow = Outflow::Discharge;
  double remove_below_d0 = 4.0;       // grains this far below the outlet leave the hopper
  int64_t threads = 1;                // worker threads; results do not depend on it
  double skin_d0 = 0.4;               // neighbour-list skin
  double wall_speed_cm_s = 20.0;      // bound on wall-grain speed during live changes
  double stiffness_scale = 1.0;       // fast classroom mode: s < 1 softens the contacts (below)
};

struct MeasureParams {
  double box_d0 = 1.56;               // side of a density box
  int64_t frame_steps = 100;          // steps averaged into one density frame
  double probe_height_d0 = 6.0;       // probe box centre above the outlet, on the axis
  int64_t spectrum_segments = 4;      // segments averaged in the power spectrum
  bool spectrum_hann = false;         // Hann window on each segment
  double fit_fmin_hz = 0.0;           // slope-fit band; 0 = above the lowest bin
  double fit_fmax_hz = 0.0;           // 0 = up to the Nyquist frequency
  double jam_time_s = 0.05;           // no outflow for this long (and KE decayed) = jam
  double stagnant_speed_cm_s = 0.5;   // a grain slower than this over the window is stagnant
  double stagnant_window_s = 0.05;
  double window_start_s = 0.0;        // analysis window (rate, spectrum, contrast); 0 = automatic
  double window_end_s = 0.0;          // 0 = automatic
  double jam_speed_cm_s = 1.0;        // rms grain speed below which the motion has decayed
  bool clear_jams = false;            // kick the grains near the outlet when a jam is found
  double kick_speed_cm_s = 30.0;      // upward speed added by that kick (lifts a grain ~4 d0)
  double kick_radius_d0 = 0.0;        // grains this close to the outlet's centre; 0 = D/2 + 3 d0
  int64_t contrast_frames = 1;        // consecutive frames averaged before the contrast
  double contrast_y_min_d0 = 0.0;     // rows of the contrast: from this height above the outlet
  double contrast_y_max_d0 = 0.0;     // to this one; 0 = 3 d0 below the free surface
};

struct PresetInfo {
  std::string title;                  // one line
  std::string description;            // "what to look for"
};

struct Params {
  ParticleParams particles;
  ContactParams contact;
  HopperParams hopper;
  RunParams run;
  MeasureParams measure;
  PresetInfo info;

  // grain diameter as a length, cm
  double d0_cm() const { return particles.diameter_cm; }
};

// A bad parameter: names the field, its value, the unit and the allowed range.
struct ParamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Checks every field against its range (param_table) and the fields against
// each other; throws ParamError naming the first that fails.
void validate(const Params& p);

// The fast classroom mode: with s = run.stiffness_scale < 1 the contacts are
// s times softer, Y' = s·Y and k_s' = s·k_s, the dampings γ' = √s·γ and
// γ_s' = √s·γ_s, and the time step Δt' = Δt/√s. Every collision then lasts
// 1/√s times longer but keeps its coefficient of restitution (γ·t_c is
// unchanged) and its friction coefficient, and the same wall time covers
// 1/√s times more simulated time. Returns the parameters the engine runs
// with (the same as `p` for s = 1; the paper's presets never change s).
Params effective_params(const Params& p);

// Container width and height actually used, cm (resolves the 0 = auto sizes).
double container_width_cm(const Params& p);
double container_height_cm(const Params& p);

const char* to_string(Outflow o);

}  // namespace hopper
