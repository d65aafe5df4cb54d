#include "app/render_movie.h"

#include <chrono>
#include <cmath>
#include <memory>

#include "app/command.h"
#include "app/render_measures.h"
#include "app/render_progress.h"
#include "engine/measurements.h"
#include "engine/simulation.h"

namespace hopper {
namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
}  // namespace

MovieResult make_movie(const MovieJob& job) {
  if (!(job.duration_s > 0))
    throw UsageError("--duration " + std::to_string(job.duration_s) +
                     " s: the movie must cover a positive simulated time");
  if (!(job.frame_dt_s > 0))
    throw UsageError("--frame-dt " + std::to_string(job.frame_dt_s) + " s: must be positive");
  if (job.skip_s < 0) throw UsageError("--skip must not be negative");
  const double dt = job.params.run.dt_s;
  const int64_t steps_per_frame = std::max<int64_t>(1, std::llround(job.frame_dt_s / dt));
  const int64_t frames = std::max<int64_t>(
      1, static_cast<int64_t>(std::floor(job.duration_s / (steps_per_frame * dt) + 1e-9)) + 1);
  const int64_t skip_steps = std::llround(job.skip_s / dt);

  MovieResult r;
  r.frames_planned = frames;
  r.steps_per_frame = steps_per_frame;
  r.path = job.movie.path;

  // the output first: a bad path fails before any simulation time is spent
  HeadlessCanvas canvas(job.movie.width, job.movie.height, job.samples);
  r.platform = canvas.context().platform();
  r.renderer = canvas.context().renderer();
  auto writer = std::make_unique<MovieWriter>(job.movie);
  r.encoder = writer->encoder();

  Simulation sim(job.params);
  const bool panels = job.style.layout == FrameLayout::ParticlesPanels;
  const bool need_measures = panels || job.style.scene.density_field ||
                             job.style.scene.color_by == ui::ColorBy::Density;
  std::unique_ptr<Measurements> meas;
  if (need_measures) {
    meas = std::make_unique<Measurements>(job.params);
  }
  // every step observed where the measurements are drawn
  // (Measurements::advance: in batches up to each frame's close)
  const auto run = [&sim, &meas](int64_t steps) {
    if (!meas) return sim.run(steps);
    while (steps > 0) steps -= meas->advance(sim, steps);
  };
  FrameComposer composer(canvas, job.style);
  PanelData pd;
  RenderProgress progress(frames, (frames - 1) * steps_per_frame * dt, job.terminal,
                          !job.progress);
  run(skip_steps);

  auto t_start = Clock::now();
  double sim_ms = 0, render_ms = 0, wait_ms = 0;
  for (int64_t k = 0; k < frames; ++k) {
    if (job.stop && job.stop->load()) {
      r.interrupted = true;
      break;
    }
    if (k > 0) {
      auto t0 = Clock::now();
      run(steps_per_frame);
      sim_ms += ms_since(t0);
    }
    auto t1 = Clock::now();
    ui::DensityFieldView field;
    if (meas) {
      field = density_field_view(*meas);
      if (panels) fill_panels(*meas, sim, pd);
    }
    ui::RgbaImage img = writer->take_buffer();
    composer.draw(sim, field, panels ? &pd : nullptr, img);
    render_ms += ms_since(t1);
    auto t2 = Clock::now();
    writer->push(std::move(img));
    wait_ms += ms_since(t2);
    r.sim_time_s = sim.time_s();
    progress.update(k + 1, sim.time_s());
  }
  writer->finish();
  progress.finish();
  r.frames = writer->frames_written();
  r.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  double n = std::max<int64_t>(1, r.frames);
  r.sim_ms_per_frame = sim_ms / n;
  r.render_ms_per_frame = render_ms / n;
  r.wait_ms_per_frame = wait_ms / n;
  return r;
}

}  // namespace hopper
