#include "app/render_reproduce.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>

#include "app/command.h"
#include "app/files.h"
#include "app/headless_canvas.h"
#include "app/preset_io.h"
#include "app/render_frame.h"
#include "app/render_measures.h"
#include "app/render_progress.h"
#include "app/screenshot.h"
#include "engine/json_writer.h"
#include "engine/measurements.h"
#include "engine/simulation.h"

namespace hopper {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

// one run of the study
struct RunSpec {
  std::string key;          // output sub-directory and image prefix
  std::string preset;
  std::vector<std::string> sets;
  double full_s, quick_s;   // simulated time
  bool keep_spacetime = false;
};

struct RunOutput {
  RunSpec spec;
  Params params;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Measurements> meas;
  double sim_s = 0, wall_s = 0;
  PanelData panels;
  ContrastResult contrast;
  RateFit rate;
  Spectrum spectrum;
  StagnantSummary stagnant;
  int64_t remaining = 0;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// simulates a run, calling `at_step` at the listed steps (before stepping on)
void simulate(RunOutput& r, double seconds, int threads, const std::vector<int64_t>& marks,
              const std::function<void(int64_t)>& at_step, const ReproduceOptions& o,
              bool& interrupted) {
  r.params = load_preset(r.spec.preset);
  for (const auto& s : r.spec.sets) apply_override(r.params, s);
  if (threads > 0) r.params.run.threads = threads;
  validate(r.params);
  r.sim = std::make_unique<Simulation>(r.params);
  r.meas = std::make_unique<Measurements>(r.params);
  r.meas->keep_full_spacetime(r.spec.keep_spacetime);
  const int64_t steps = std::max<int64_t>(1, std::llround(seconds / r.params.run.dt_s));
  int64_t last = steps;
  for (int64_t k : marks) last = std::max(last, k);
  RenderProgress progress(last, last * r.params.run.dt_s, o.terminal, !o.progress, "step");
  auto t0 = Clock::now();
  size_t next_mark = 0;
  const int64_t chunk = 500;
  while (r.sim->steps() < last) {
    if (o.stop && o.stop->load()) {
      interrupted = true;
      break;
    }
    while (next_mark < marks.size() && marks[next_mark] <= r.sim->steps()) at_step(marks[next_mark++]);
    int64_t to = last;
    if (next_mark < marks.size()) to = std::min(to, marks[next_mark]);
    to = std::min(to, r.sim->steps() + chunk);
    // every step observed (in batches up to each frame's close)
    while (r.sim->steps() < to) r.meas->advance(*r.sim, to - r.sim->steps());
    progress.update(r.sim->steps(), r.sim->time_s());
  }
  while (!interrupted && next_mark < marks.size()) at_step(marks[next_mark++]);
  progress.finish();
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  r.sim_s = r.sim->time_s();
  fill_panels(*r.meas, *r.sim, r.panels);
  r.contrast = r.meas->contrast();
  r.rate = r.meas->flow_rate();
  r.spectrum = r.meas->spectrum();
  r.stagnant = r.meas->stagnant();
  r.remaining = r.meas->remaining();
}

// a caption line centred over [x0, x1]
void caption(ImDrawList* dl, float x0, float x1, float y, const std::string& s, ImU32 col) {
  ImVec2 ts = ImGui::CalcTextSize(s.c_str());
  dl->AddText(ImVec2(0.5f * (x0 + x1 - ts.x), y), col, s.c_str());
}

void write_summary_json(const fs::path& dir, const RunOutput& r) {
  JsonWriter j;
  j.begin_object();
  j.value("preset", r.spec.preset);
  j.begin_array("overrides");
  for (const auto& s : r.spec.sets) j.value(nullptr, s);
  j.end_array();
  j.value("simulated_s", r.sim_s);
  j.value("steps", r.sim->steps());
  j.value("wall_s", r.wall_s);
  j.value("in_hopper", r.sim->in_hopper());
  j.value("passed", r.sim->passed());
  r.meas->write_summary(j);
  j.end_object();
  write_file_atomic((dir / "summary.json").string(), j.str() + "\n");
}

std::string alpha_text(const Spectrum& s) {
  if (s.empty()) return "no spectrum (series too short)";
  if (!s.fit.ok) return "no fit (" + s.fit.why + ")";
  char buf[160];
  std::snprintf(buf, sizeof buf, "α = %.2f ± %.2f over %.3g–%.4g Hz (%.1f decades, %d segments of %zu frames)",
                s.fit.alpha, s.fit.alpha_err, s.fit.fmin_hz, s.fit.fmax_hz, s.fit.decades,
                s.segments, s.segment_length);
  return buf;
}

std::string contrast_text(const ContrastResult& c) {
  if (!c.ok) return "not measured (" + c.why + ")";
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "%.3f (counting noise %.3f, ratio %.2f; %d full-width rows %.1f–%.1f cm, %lld frames)",
                c.contrast, c.poisson, c.ratio, c.rows, c.y_min_cm, c.y_max_cm,
                static_cast<long long>(c.frames));
  return buf;
}

std::string rate_text(const RateFit& r) {
  if (!r.ok) return "no steady outflow";
  char buf[128];
  std::snprintf(buf, sizeof buf, "%.0f ± %.0f grains/s over %.3f–%.3f s", r.rate_per_s,
                r.err_per_s, r.t0_s, r.t1_s);
  return buf;
}

}  // namespace

ReproduceResult reproduce(const ReproduceOptions& o) {
  if (o.out_dir.empty()) throw UsageError("--out is required: the directory for the figures");
  if (!(o.scale > 0) || o.scale > 100)
    throw UsageError("--scale " + std::to_string(o.scale) + ": allowed (0, 100]");
  prepare_output_dir(o.out_dir, "report.md", o.force);
  const fs::path out(o.out_dir);
  auto t_start = Clock::now();
  ReproduceResult res;
  bool interrupted = false;

  // lengths: full, quick (simulated seconds)
  std::vector<RunSpec> specs = {
      {"fig1", "fig1", {}, 0, 0},
      {"fig2", "fig2", {}, 1.5, 0.5, true},
      {"fig3", "fig3", {}, 4.0, 1.0},
      {"fig4", "fig4", {}, 3.0, 0.8},
      {"fig3_mu0", "fig3", {"contact.mu=0"}, 4.0, 1.0},
      {"fig3_smooth", "fig3_smooth", {}, 4.0, 1.0},
  };
  auto length = [&](const RunSpec& s) { return (o.quick ? s.quick_s : s.full_s) * o.scale; };

  HeadlessCanvas canvas(o.width, o.height);
  const float W = float(o.width), H = float(o.height);
  ui::PlotTheme th = ui::PlotTheme::light();
  auto save = [&](const std::string& name) {
    ui::RgbaImage img;
    canvas.end(img);
    std::string path = (out / name).string();
    write_png(path, img);
    res.images.push_back(name);
  };
  auto say = [&](const std::string& s) {
    if (o.progress) std::fprintf(stderr, "%s\n", s.c_str());
  };
  std::vector<std::unique_ptr<RunOutput>> runs;

  // --- Fig. 1: density snapshots at 0, 10k, 100k, 140k steps
  {
    auto r = std::make_unique<RunOutput>();
    r->spec = specs[0];
    // the snapshot steps shrink with `scale` only below the quick scale
    double snap_scale = std::min(1.0, o.scale);
    std::vector<int64_t> paper_steps = {0, 10000, 100000, 140000};
    std::vector<int64_t> marks;
    for (int64_t s : paper_steps) marks.push_back(std::llround(s * snap_scale));
    std::vector<ui::RenderScene> dens(4), grains(4);
    std::vector<int64_t> shown(4);
    ui::SceneBuilder builder;
    ui::SceneStyle ds;
    ds.grains = false;
    ds.density_field = true;
    ui::SceneStyle gs;
    gs.color_by = ui::ColorBy::Layer;
    int idx = 0;
    say("fig1: " + std::to_string(marks.back()) + " steps, snapshots at 0, 10k, 100k, 140k");
    // a density frame averages frame_steps steps: "0 steps" shows the first frame
    std::vector<int64_t> capture = marks;
    for (auto& c : capture) c = std::max<int64_t>(c, load_preset("fig1").measure.frame_steps);
    simulate(*r, 0, o.threads, capture, [&](int64_t) {
      ui::DensityFieldView f = density_field_view(*r->meas);
      builder.build(*r->sim, ds, f, dens[idx]);
      builder.build(*r->sim, gs, f, grains[idx]);
      shown[idx] = r->sim->steps();
      ++idx;
    }, o, interrupted);
    const float col_w = W / 4;
    for (int pass = 0; pass < 2 && !interrupted; ++pass) {
      canvas.begin(ui::rgba(255, 255, 255));
      ImDrawList* dl = canvas.draw_list();
      // the font size is known inside a frame only
      const float f = ImGui::GetFontSize(), top = 3.2f * f;
      dl->AddText(ImVec2(0.6f * f, 0.3f * f), th.text,
                  pass == 0 ? "Fig. 1: density (boxes of 1.56 d0, 100-step frames; dark = low density), θ = 30°, D = 8 d0"
                            : "Fig. 1: the same runs, grains coloured by initial height");
      for (int k = 0; k < 4; ++k) {
        ui::RenderScene& sc = pass == 0 ? dens[k] : grains[k];
        ImVec2 a(k * col_w, top), b((k + 1) * col_w, H - 0.5f * f);
        sc.view = ui::hopper_view(*r->sim, int(b.x - a.x), int(b.y - a.y), 0.6f * f);
        canvas.draw_scene(sc, a, b);
        caption(dl, a.x, b.x, 1.7f * f, std::to_string(shown[k]) + " steps (t = " +
                                             fmt("%.3f", shown[k] * r->params.run.dt_s) + " s)",
                th.text);
      }
      save(pass == 0 ? "fig1_density.png" : "fig1_grains.png");
    }
    if (!interrupted) write_summary_json(out, *r);
    runs.push_back(std::move(r));
  }

  // --- the runs for Figs. 2-4 and the comparisons
  for (size_t i = 1; i < specs.size() && !interrupted; ++i) {
    auto r = std::make_unique<RunOutput>();
    r->spec = specs[i];
    say(specs[i].key + ": " + fmt("%.2f", length(specs[i])) + " s simulated (preset " +
        specs[i].preset + ")");
    simulate(*r, length(specs[i]), o.threads, {}, [](int64_t) {}, o, interrupted);
    if (!interrupted) {
      fs::create_directories(out / specs[i].key);
      write_summary_json(out / specs[i].key, *r);
    }
    runs.push_back(std::move(r));
  }
  auto run = [&](const std::string& key) -> RunOutput* {
    for (auto& r : runs)
      if (r->spec.key == key) return r.get();
    return nullptr;
  };
  if (!interrupted) {
    float f = 0;
    ui::HeatmapTexture heat;
    auto colorbar = [&](Colormap m) {
      return ui::texture_id(canvas.renderer().colormap_texture(ui::colormap_table256(m)));
    };
    // Fig. 2: the space–time plot
    {
      RunOutput& r = *run("fig2");
      canvas.begin(ui::rgba(255, 255, 255));
      r.panels.space_time.title = "Fig. 2: density on the axis against height and time (θ = 10°, D = 10 d0; dark = low density)";
      ui::draw_space_time(canvas.draw_list(), ImVec2(0, 0), ImVec2(W, H), r.panels.space_time, heat,
                          colorbar(r.panels.space_time.map), th);
      save("fig2_space_time.png");
    }
    // Fig. 3: the probe and its spectrum
    {
      RunOutput& r = *run("fig3");
      canvas.begin(ui::rgba(255, 255, 255));
      r.panels.probe.title = "Fig. 3a: " + r.panels.probe.title;
      r.panels.spectrum.title = "Fig. 3b: power spectrum (log-log)";
      ui::draw_series(canvas.draw_list(), ImVec2(0, 0), ImVec2(W / 2 - 4, H), r.panels.probe, th);
      ui::draw_spectrum(canvas.draw_list(), ImVec2(W / 2 + 4, 0), ImVec2(W, H), r.panels.spectrum, th);
      save("fig3_probe_spectrum.png");
    }
    // Fig. 4: the grains left, coloured by speed (stagnant = dark), and the discharge
    {
      RunOutput& r = *run("fig4");
      canvas.begin(ui::rgba(255, 255, 255));
      ImDrawList* dl = canvas.draw_list();
      f = ImGui::GetFontSize();
      ui::SceneBuilder b;
      ui::SceneStyle st;
      st.color_by = ui::ColorBy::Speed;
      st.speed_max_cm_s = 5.0;
      ui::RenderScene sc;
      b.build(*r.sim, st, density_field_view(*r.meas), sc);
      ImVec2 a(0, 3.0f * f), e(W * 0.6f, H);
      sc.view = ui::hopper_view(*r.sim, int(e.x - a.x), int(e.y - a.y), f);
      canvas.draw_scene(sc, a, e);
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "Fig. 4: θ = 150°, γ_s = 0; t = %.3f s: %lld grains left (paper: 314), %lld stagnant "
                    "next to the walls", r.sim_s, static_cast<long long>(r.remaining),
                    static_cast<long long>(r.stagnant.in_wall_zones));
      dl->AddText(ImVec2(0.6f * f, 0.3f * f), th.text, buf);
      dl->AddText(ImVec2(0.6f * f, 1.5f * f), th.muted, "grains coloured by speed, 0 (dark) to 5 cm/s");
      ui::draw_colorbar(dl, ImVec2(e.x - 3.5f * f, a.y + 2 * f), ImVec2(e.x - 2.5f * f, a.y + 14 * f),
                        colorbar(st.value_map), 0, 5, "cm/s", th);
      ui::draw_discharge(dl, ImVec2(W * 0.6f + 4, 3.0f * f), ImVec2(W, H), r.panels.discharge, th);
      save("fig4_stagnant.png");
    }
    // the comparisons: space–time and spectrum, with friction, without, smooth walls
    {
      canvas.begin(ui::rgba(255, 255, 255));
      ImDrawList* dl = canvas.draw_list();
      const char* names[3] = {"fig3", "fig3_mu0", "fig3_smooth"};
      const char* labels[3] = {"Fig. 3 set-up (μ = 0.5, rough walls)", "μ = 0 (no friction)",
                               "smooth walls (r = 0)"};
      std::vector<std::unique_ptr<ui::HeatmapTexture>> texs;
      float rh = H / 3;
      for (int k = 0; k < 3; ++k) {
        RunOutput& r = *run(names[k]);
        texs.push_back(std::make_unique<ui::HeatmapTexture>());
        ui::SpaceTimeView stv = r.panels.space_time;
        stv.title = std::string(labels[k]) + ": space–time";
        ui::SpectrumView sv = r.panels.spectrum;
        sv.title = std::string(labels[k]) + ": spectrum";
        ui::draw_space_time(dl, ImVec2(0, k * rh), ImVec2(W / 2 - 4, (k + 1) * rh - 4), stv,
                            *texs.back(), colorbar(stv.map), th);
        ui::draw_spectrum(dl, ImVec2(W / 2 + 4, k * rh), ImVec2(W, (k + 1) * rh - 4), sv, th);
      }
      save("comparison.png");
    }

    // the report
    RunOutput& r1 = *run("fig1");
    RunOutput& r2 = *run("fig2");
    RunOutput& r3 = *run("fig3");
    RunOutput& r4 = *run("fig4");
    RunOutput& rm = *run("fig3_mu0");
    RunOutput& rs = *run("fig3_smooth");
    std::ostringstream md;
    md << "# Ristow & Herrmann 1993, reproduced\n\n";
    md << "Scale: " << (o.quick ? "quick" : "full");
    if (o.scale != 1) md << " × " << o.scale;
    md << ". Every figure below is measured by this program on the paper's presets; the "
          "paper's statement is beside it. Nothing was tuned to match.\n\n";
    md << "| run | preset | simulated | steps | wall |\n| --- | --- | --- | --- | --- |\n";
    for (auto& r : runs) {
      std::string pre = r->spec.preset;
      for (auto& s : r->spec.sets) pre += " `--set " + s + "`";
      md << "| " << r->spec.key << " | " << pre << " | " << fmt("%.3f s", r->sim_s) << " | "
         << r->sim->steps() << " | " << fmt("%.1f s", r->wall_s) << " |\n";
    }
    md << "\n## Fig. 1: density waves in a 30° hopper\n\n";
    md << "![density snapshots](fig1_density.png)\n\n![grains by initial height](fig1_grains.png)\n\n";
    md << "| quantity | measured | paper |\n| --- | --- | --- |\n";
    md << "| grains in the hopper at the last snapshot | " << r1.sim->in_hopper() << " of "
       << r1.sim->total() << " | ≈1500 grains at the start |\n";
    md << "| density contrast of the outflow | " << contrast_text(r1.contrast)
       << " | holes open near the outlet and travel upwards, attenuated |\n";
    md << "| flow rate | " << rate_text(r1.rate) << " | — |\n";
    md << "\n## Fig. 2: space–time plot, 10° hopper\n\n![space-time](fig2_space_time.png)\n\n";
    md << "| quantity | measured | paper |\n| --- | --- | --- |\n";
    md << "| density contrast | " << contrast_text(r2.contrast)
       << " | curved low-density stripes of random amplitude and sequence |\n";
    md << "| flow rate | " << rate_text(r2.rate) << " | — |\n";
    md << "\n## Fig. 3: 1/f noise above the outlet\n\n![probe and spectrum](fig3_probe_spectrum.png)\n\n";
    md << "| quantity | measured | paper |\n| --- | --- | --- |\n";
    md << "| spectral exponent (P ∝ 1/f^α) | " << alpha_text(r3.spectrum)
       << " | slope ≈ −1 over nearly two decades |\n";
    md << "| probe | box of " << fmt("%.2f", r3.meas->grid().box_cm / r3.params.d0_cm())
       << " d0 at " << fmt("%.1f", r3.meas->probe_height_d0()) << " d0 above the outlet, "
       << r3.meas->probe_series().size() << " frames | box of 1.56 d0 at 4 d0 (text) or 6 d0 (caption) |\n";
    md << "| density contrast | " << contrast_text(r3.contrast) << " | — |\n";
    md << "\n## Fig. 4: stagnant zones in a 150° hopper\n\n![stagnant zones](fig4_stagnant.png)\n\n";
    md << "| quantity | measured | paper |\n| --- | --- | --- |\n";
    md << "| grains left when the flow stops | " << r4.remaining
       << (r4.meas->jam().stopped_once() ? " (flow stopped at " + fmt("%.3f s", r4.meas->jam().stop_time_s()) + ")"
                                         : " (still flowing at the end of the run)")
       << " | 314 |\n";
    md << "| stagnant grains in zones at the walls | " << r4.stagnant.in_wall_zones << " (left "
       << r4.stagnant.zone_left << ", right " << r4.stagnant.zone_right << "; "
       << r4.stagnant.stagnant << " stagnant in all, speed < "
       << fmt("%.2g", r4.params.measure.stagnant_speed_cm_s) << " cm/s over "
       << fmt("%.3g", r4.params.measure.stagnant_window_s) << " s) | stagnant zones next to the walls |\n";
    md << "\n## Without friction, with smooth walls\n\n![comparison](comparison.png)\n\n";
    md << "| run | α | density contrast | paper |\n| --- | --- | --- | --- |\n";
    md << "| μ = 0.5, rough | " << alpha_text(r3.spectrum) << " | " << contrast_text(r3.contrast)
       << " | waves, 1/f |\n";
    md << "| μ = 0 | " << alpha_text(rm.spectrum) << " | " << contrast_text(rm.contrast)
       << " | waves disappear, homogeneous outflow density |\n";
    md << "| smooth walls | " << alpha_text(rs.spectrum) << " | " << contrast_text(rs.contrast)
       << " | waves disappear; spectrum curves upwards at high frequency |\n";
    md << "\nThe contrast is the rms over full-width rows of the relative standard deviation of "
          "their count; the counting-noise figure beside it is what independent placement would "
          "give, so a ratio near 1 means no pattern beyond noise. Each run's `summary.json` holds "
          "every figure with the window and options behind it.\n";
    res.report_path = (out / "report.md").string();
    write_file_atomic(res.report_path, md.str());
  }
  res.interrupted = interrupted;
  res.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return res;
}

}  // namespace hopper
