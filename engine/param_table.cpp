#include "engine/param_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/memory_estimate.h"

namespace hopper {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

FieldSpec real(const char* key, const char* unit, double lo, double hi, bool live,
               double* (*acc)(Params&), const char* doc) {
  FieldSpec f{key, FieldKind::Real, unit, lo, hi, doc, live, ""};
  f.real = acc;
  return f;
}
FieldSpec integer(const char* key, const char* unit, double lo, double hi, bool live,
                  int64_t* (*acc)(Params&), const char* doc) {
  FieldSpec f{key, FieldKind::Integer, unit, lo, hi, doc, live, ""};
  f.integer = acc;
  return f;
}
FieldSpec boolean(const char* key, bool live, bool* (*acc)(Params&), const char* doc) {
  FieldSpec f{key, FieldKind::Boolean, "", 0, 1, doc, live, ""};
  f.boolean = acc;
  return f;
}
FieldSpec text(const char* key, std::string* (*acc)(Params&), const char* doc) {
  FieldSpec f{key, FieldKind::Text, "", 0, 0, doc, false, ""};
  f.text = acc;
  return f;
}

std::vector<FieldSpec> make_table() {
  std::vector<FieldSpec> t;
  // [preset]
  t.push_back(text("preset.title", [](Params& p) { return &p.info.title; },
                   "One-line title shown by `hopper presets` and the GUI."));
  t.push_back(text("preset.description", [](Params& p) { return &p.info.description; },
                   "What to look for in this set-up, one paragraph."));
  // [particles]
  t.push_back(integer("particles.count", "", 1, 5e6, false,
                      [](Params& p) { return &p.particles.count; },
                      "N, the number of flowing grains."));
  t.push_back(real("particles.diameter_cm", "cm", 1e-3, 10, false,
                   [](Params& p) { return &p.particles.diameter_cm; },
                   "d0, the mean grain diameter; lengths in d0 are multiples of it."));
  t.push_back(real("particles.polydispersity", "", 0, 0.3, false,
                   [](Params& p) { return &p.particles.polydispersity; },
                   "w/d0, relative width of the Gaussian of diameters (0 = all equal); "
                   "truncated at ±3w and never below 0.5 d0."));
  t.push_back(real("particles.density_g_cm3", "g/cm^3", 0.01, 100, false,
                   [](Params& p) { return &p.particles.density_g_cm3; },
                   "ρ; a grain's mass is that of a sphere, ρ·(π/6)·d³."));
  t.push_back(integer("particles.seed", "", 0, 9.007199254740992e15, false,
                      [](Params& p) { return &p.particles.seed; },
                      "Random seed of placement, sizes, wall roughness and re-insertion."));
  t.push_back(real("particles.fill_factor", "", 1.2, 20, false,
                   [](Params& p) { return &p.particles.fill_factor; },
                   "Height of the initial random placement relative to the dense packing."));
  // [contact]
  t.push_back(real("contact.Y_g_s2", "g/s^2", 1, 1e12, false,
                   [](Params& p) { return &p.contact.Y_g_s2; },
                   "Y, normal spring stiffness (eq. 1a): F = Y·overlap."));
  t.push_back(real("contact.gamma_hz", "1/s", 0, 1e7, true,
                   [](Params& p) { return &p.contact.gamma_hz; },
                   "γ, normal damping (eq. 1b): F = γ·m_eff·v_n."));
  t.push_back(real("contact.gamma_s_hz", "1/s", 0, 1e7, true,
                   [](Params& p) { return &p.contact.gamma_s_hz; },
                   "γ_s, tangential damping (eqs. 2a, 2c): F = γ_s·m_eff·v_t."));
  t.push_back(real("contact.k_s_g_s2", "g/s^2", 0, 1e12, true,
                   [](Params& p) { return &p.contact.k_s_g_s2; },
                   "k_s, tangential (Cundall-Strack) spring stiffness (eq. 2b); 0 = no spring."));
  t.push_back(real("contact.mu", "", 0, 10, true, [](Params& p) { return &p.contact.mu; },
                   "μ, Coulomb friction coefficient: |F_t| ≤ μ·F_n; 0 = no friction."));
  t.push_back(boolean("contact.rotation", false, [](Params& p) { return &p.contact.rotation; },
                      "Integrate grain rotation (the paper's static-friction runs: false)."));
  t.push_back(boolean("contact.clamp_normal", false,
                      [](Params& p) { return &p.contact.clamp_normal; },
                      "Clamp F_n at 0, so that a separating contact never attracts."));
  // [hopper]
  t.push_back(real("hopper.theta_deg", "deg", 10, 180, true,
                   [](Params& p) { return &p.hopper.theta_deg; },
                   "θ, full opening angle between the two walls (180 = flat bottom)."));
  t.push_back(real("hopper.outlet_d0", "d0", 1, 200, true,
                   [](Params& p) { return &p.hopper.outlet_d0; },
                   "D, free gap between the innermost wall grains at the outlet."));
  t.push_back(real("hopper.roughness", "", 0, 0.8, true,
                   [](Params& p) { return &p.hopper.roughness; },
                   "r, wall roughness: wall grains are d_w or d_w·(1−r) at random; 0 = smooth."));
  t.push_back(real("hopper.wall_d0", "d0", 0.2, 5, false,
                   [](Params& p) { return &p.hopper.wall_d0; },
                   "d_w, diameter of the large wall grains."));
  t.push_back(real("hopper.width_d0", "d0", 0, 1e5, false,
                   [](Params& p) { return &p.hopper.width_d0; },
                   "W, width of the vertical part of the container; 0 = sized from N."));
  t.push_back(real("hopper.height_d0", "d0", 0, 1e6, false,
                   [](Params& p) { return &p.hopper.height_d0; },
                   "H, height of the container above the outlet; 0 = sized from N."));
  t.push_back(boolean("hopper.gate_closed", true,
                      [](Params& p) { return &p.hopper.gate_closed; },
                      "A row of wall grains closes the outlet (open it to start the flow)."));
  // [run]
  t.push_back(real("run.dt_s", "s", 1e-9, 1e-2, false, [](Params& p) { return &p.run.dt_s; },
                   "Δt, the time step; refused above t_c/5, warned above t_c/20."));
  t.push_back(real("run.gravity_cm_s2", "cm/s^2", 0, 1e5, true,
                   [](Params& p) { return &p.run.gravity_cm_s2; },
                   "g, gravitational acceleration, pointing down (−y)."));
  {
    FieldSpec f{"run.outflow", FieldKind::Choice, "", 0, 1,
                "discharge: grains below the outlet are removed and counted; recirculate: "
                "they are put back at random free places above the pile.",
                true, "discharge|recirculate"};
    f.outflow = [](Params& p) { return &p.run.outflow; };
    t.push_back(f);
  }
  t.push_back(real("run.remove_below_d0", "d0", 0.5, 1000, false,
                   [](Params& p) { return &p.run.remove_below_d0; },
                   "Grains whose centre falls this far below the outlet leave the hopper."));
  t.push_back(integer("run.threads", "", 1, 256, false, [](Params& p) { return &p.run.threads; },
                      "Worker threads of the engine, used while they make the step faster (timed every "
                      "8192 steps); results are bit-identical for any count."));
  t.push_back(real("run.skin_d0", "d0", 0.01, 2, false, [](Params& p) { return &p.run.skin_d0; },
                   "Neighbour-list skin: the list is rebuilt when a grain moved half of it."));
  t.push_back(real("run.wall_speed_cm_s", "cm/s", 0.01, 1000, false,
                   [](Params& p) { return &p.run.wall_speed_cm_s; },
                   "Fastest a wall grain moves (or grows) while θ, D or r change live."));
  t.push_back(real("run.stiffness_scale", "", 1e-4, 1, false,
                   [](Params& p) { return &p.run.stiffness_scale; },
                   "Fast classroom mode: s < 1 makes contacts s times softer (Y, k_s) with "
                   "dampings times sqrt(s) and the time step over sqrt(s), keeping restitution "
                   "and friction; 1 = the model as given (the paper's presets)."));
  // [measure]
  t.push_back(real("measure.box_d0", "d0", 0.5, 20, false,
                   [](Params& p) { return &p.measure.box_d0; },
                   "Side of the square density boxes (paper: 1.56 d0)."));
  t.push_back(integer("measure.frame_steps", "steps", 1, 1e6, false,
                      [](Params& p) { return &p.measure.frame_steps; },
                      "Steps averaged into one density frame (paper: 100)."));
  t.push_back(real("measure.probe_height_d0", "d0", 0, 1e5, true,
                   [](Params& p) { return &p.measure.probe_height_d0; },
                   "Height of the probe box above the outlet, on the axis (paper: 4 or 6 d0)."));
  t.push_back(integer("measure.spectrum_segments", "", 1, 1024, false,
                      [](Params& p) { return &p.measure.spectrum_segments; },
                      "Segments of the probe series averaged in the power spectrum (paper: 4)."));
  t.push_back(boolean("measure.spectrum_hann", false,
                      [](Params& p) { return &p.measure.spectrum_hann; },
                      "Apply a Hann window to each spectrum segment."));
  t.push_back(real("measure.fit_fmin_hz", "Hz", 0, 1e9, false,
                   [](Params& p) { return &p.measure.fit_fmin_hz; },
                   "Lower end of the spectral slope fit; 0 = the lowest non-zero bin."));
  t.push_back(real("measure.fit_fmax_hz", "Hz", 0, 1e9, false,
                   [](Params& p) { return &p.measure.fit_fmax_hz; },
                   "Upper end of the spectral slope fit; 0 = the highest bin below the Nyquist "
                   "frequency."));
  t.push_back(real("measure.jam_time_s", "s", 1e-4, 1e4, false,
                   [](Params& p) { return &p.measure.jam_time_s; },
                   "No grain out for this long, with the motion decayed, is a jam."));
  t.push_back(real("measure.stagnant_speed_cm_s", "cm/s", 0, 1e4, false,
                   [](Params& p) { return &p.measure.stagnant_speed_cm_s; },
                   "A grain whose speed stays below this over the window is stagnant."));
  t.push_back(real("measure.stagnant_window_s", "s", 1e-4, 1e4, false,
                   [](Params& p) { return &p.measure.stagnant_window_s; },
                   "Window over which a stagnant grain stays slow."));
  t.push_back(real("measure.window_start_s", "s", 0, 1e4, false,
                   [](Params& p) { return &p.measure.window_start_s; },
                   "Start of the analysis window of the flow rate, spectrum and contrast; "
                   "0 = when 10% of the run's outflow had passed and the initial fall has "
                   "come to rest."));
  t.push_back(real("measure.window_end_s", "s", 0, 1e4, false,
                   [](Params& p) { return &p.measure.window_end_s; },
                   "End of the analysis window; 0 = when 90% had passed (discharge) or the "
                   "run's end (recirculate)."));
  t.push_back(real("measure.jam_speed_cm_s", "cm/s", 0, 1e4, false,
                   [](Params& p) { return &p.measure.jam_speed_cm_s; },
                   "The motion has decayed (a jam is possible) when the rms grain speed is "
                   "below this."));
  t.push_back(boolean("measure.clear_jams", true,
                      [](Params& p) { return &p.measure.clear_jams; },
                      "When a jam is found, kick the grains near the outlet upwards and go "
                      "on, counting avalanches between jams."));
  t.push_back(real("measure.kick_speed_cm_s", "cm/s", 0, 1e4, true,
                   [](Params& p) { return &p.measure.kick_speed_cm_s; },
                   "Upward speed added to the grains near the outlet to clear a jam."));
  t.push_back(real("measure.kick_radius_d0", "d0", 0, 1e4, true,
                   [](Params& p) { return &p.measure.kick_radius_d0; },
                   "Grains whose centre is this close to the outlet's centre get the kick; "
                   "0 = D/2 + 3 d0 (the arch and the grains resting on it)."));
  t.push_back(integer("measure.contrast_frames", "frames", 1, 1e6, false,
                      [](Params& p) { return &p.measure.contrast_frames; },
                      "Consecutive density frames averaged before the density contrast is "
                      "taken (longer windows suppress counting noise and fast waves)."));
  t.push_back(real("measure.contrast_y_min_d0", "d0", 0, 1e5, false,
                   [](Params& p) { return &p.measure.contrast_y_min_d0; },
                   "Lowest rows of the density contrast: from this height above the outlet."));
  t.push_back(real("measure.contrast_y_max_d0", "d0", 0, 1e5, false,
                   [](Params& p) { return &p.measure.contrast_y_max_d0; },
                   "Highest rows of the density contrast; 0 = 3 d0 below the free surface, "
                   "frame by frame."));
  return t;
}

size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t prev = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t cur = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return row[b.size()];
}

std::string format_number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

[[noreturn]] void bad_value(const FieldSpec& f, std::string_view text, const char* what) {
  std::ostringstream m;
  m << f.key << " = " << text << ": " << what << "; allowed: " << range_text(f);
  throw ParamError(m.str());
}

}  // namespace

const std::vector<FieldSpec>& param_table() {
  static const std::vector<FieldSpec> table = make_table();
  return table;
}

const FieldSpec* find_field(std::string_view key) {
  const FieldSpec* suffix_match = nullptr;
  int suffix_count = 0;
  for (const FieldSpec& f : param_table()) {
    std::string_view k = f.key;
    if (k == key) return &f;
    size_t dot = k.rfind('.');
    if (dot != std::string_view::npos && k.substr(dot + 1) == key) {
      suffix_match = &f;
      ++suffix_count;
    }
  }
  return suffix_count == 1 ? suffix_match : nullptr;
}

std::string closest_key(std::string_view key) {
  std::string best;
  size_t best_d = std::numeric_limits<size_t>::max();
  for (const FieldSpec& f : param_table()) {
    std::string_view k = f.key;
    size_t d = edit_distance(key, k);
    size_t dot = k.rfind('.');
    if (dot != std::string_view::npos) d = std::min(d, edit_distance(key, k.substr(dot + 1)));
    if (d < best_d) {
      best_d = d;
      best = f.key;
    }
  }
  return best;
}

std::string range_text(const FieldSpec& f) {
  std::string unit = f.unit[0] ? std::string(" ") + f.unit : std::string();
  switch (f.kind) {
    case FieldKind::Real:
    case FieldKind::Integer:
      return (f.kind == FieldKind::Integer ? "integer in [" : "[") + format_number(f.min) + ", " +
             (std::isinf(f.max) ? std::string("inf") : format_number(f.max)) + "]" + unit;
    case FieldKind::Boolean:
      return "true or false";
    case FieldKind::Text:
      return "text";
    case FieldKind::Choice: {
      std::string c = f.choices;
      std::replace(c.begin(), c.end(), '|', ',');
      return "one of {" + c + "}";
    }
  }
  return "";
}

void set_field_real(Params& p, const FieldSpec& f, double v) {
  std::string text = format_number(v);
  if (!std::isfinite(v)) bad_value(f, text, "not a finite number");
  switch (f.kind) {
    case FieldKind::Real:
      if (v < f.min || v > f.max) bad_value(f, text, "out of range");
      *f.real(p) = v;
      return;
    case FieldKind::Integer:
      if (v != std::floor(v)) bad_value(f, text, "not an integer");
      if (v < f.min || v > f.max) bad_value(f, text, "out of range");
      *f.integer(p) = static_cast<int64_t>(v);
      return;
    case FieldKind::Boolean:
      if (v != 0 && v != 1) bad_value(f, text, "not a boolean");
      *f.boolean(p) = v != 0;
      return;
    case FieldKind::Choice:
      if (v != 0 && v != 1) bad_value(f, text, "not a valid choice index");
      *f.outflow(p) = v == 0 ? Outflow::Discharge : Outflow::Recirculate;
      return;
    case FieldKind::Text:
      *f.text(p) = text;
      return;
  }
}

void set_field(Params& p, const FieldSpec& f, std::string_view text) {
  switch (f.kind) {
    case FieldKind::Real:
    case FieldKind::Integer: {
      std::string s(text);
      char* end = nullptr;
      double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size()) bad_value(f, text, "not a number");
      set_field_real(p, f, v);
      return;
    }
    case FieldKind::Boolean:
      if (text == "true" || text == "1" || text == "on" || text == "yes") {
        *f.boolean(p) = true;
      } else if (text == "false" || text == "0" || text == "off" || text == "no") {
        *f.boolean(p) = false;
      } else {
        bad_value(f, text, "not a boolean");
      }
      return;
    case FieldKind::Choice:
      if (text == "discharge") {
        *f.outflow(p) = Outflow::Discharge;
      } else if (text == "recirculate") {
        *f.outflow(p) = Outflow::Recirculate;
      } else {
        bad_value(f, text, "not a valid choice");
      }
      return;
    case FieldKind::Text:
      *f.text(p) = std::string(text);
      return;
  }
}

std::string field_to_string(const Params& p, const FieldSpec& f) {
  Params& q = const_cast<Params&>(p);  // accessors are shared by readers and writers
  switch (f.kind) {
    case FieldKind::Real:
      return format_number(*f.real(q));
    case FieldKind::Integer:
      return std::to_string(*f.integer(q));
    case FieldKind::Boolean:
      return *f.boolean(q) ? "true" : "false";
    case FieldKind::Choice:
      return to_string(*f.outflow(q));
    case FieldKind::Text:
      return *f.text(q);
  }
  return "";
}

double field_value(const Params& p, const FieldSpec& f) {
  Params& q = const_cast<Params&>(p);
  switch (f.kind) {
    case FieldKind::Real:
      return *f.real(q);
    case FieldKind::Integer:
      return static_cast<double>(*f.integer(q));
    case FieldKind::Boolean:
      return *f.boolean(q) ? 1.0 : 0.0;
    case FieldKind::Choice:
      return *f.outflow(q) == Outflow::Discharge ? 0.0 : 1.0;
    case FieldKind::Text:
      return 0.0;
  }
  return 0.0;
}

std::string presets_reference_markdown() {
  std::ostringstream md;
  const Params defaults;
  md << "# Preset reference\n\n"
        "Generated by `hopper presets --reference` from the parameter table "
        "(engine/param_table.cpp); a test checks that this file matches it.\n\n"
        "A preset is a TOML file. Every key is optional: a missing key keeps its default "
        "(or the value of the preset named by `base`). Keys are grouped in tables, and the "
        "same dotted names work with `--set key=value` (a unique last part, such as "
        "`outlet_d0`, is enough). Lengths ending in `_d0` are in units of the mean grain "
        "diameter d0. Keys marked *live* can be changed while a simulation runs.\n\n"
        "`base = \"NAME\"` at the top level starts from another preset (built-in name or "
        "file path) and overrides it.\n\n";
  std::string section;
  for (const FieldSpec& f : param_table()) {
    std::string key = f.key;
    std::string sec = key.substr(0, key.find('.'));
    if (sec != section) {
      section = sec;
      md << "\n## [" << sec << "]\n\n| key | default | allowed | live | meaning |\n"
         << "| --- | --- | --- | --- | --- |\n";
    }
    std::string def = field_to_string(defaults, f);
    if (f.kind == FieldKind::Text) def = "\"" + def + "\"";
    md << "| `" << key << "` | " << def << " | " << range_text(f) << " | "
       << (f.live ? "live" : "") << " | " << f.doc << " |\n";
  }
  md << "\n## Size limits\n\n"
        "Besides each key's range, a run is refused before anything is allocated when its "
        "neighbour grid would have more than "
     << static_cast<int64_t>(kMaxGridCells) << " cells, its density boxes would number more than "
     << static_cast<int64_t>(kMaxDensityBoxes)
     << " (both follow from the container's size, `particles.diameter_cm` and "
        "`measure.box_d0`), or the memory it is estimated to need (grains, wall grains, cells, "
        "boxes and the density frames of the whole run) exceeds "
     << static_cast<int>(kMachineFraction * 100)
     << "% of the memory the machine (or the container it runs in) allows. The message "
        "gives the estimate and its parts.\n";
  return md.str();
}

}  // namespace hopper
