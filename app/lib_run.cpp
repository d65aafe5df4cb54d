// run_simulation(): the headless run and its output files (docs/outputs.md).
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "app/command.h"
#include "app/files.h"
#include "app/image_png.h"
#include "app/preset_io.h"
#include "app/run.h"
#include "engine/checkpoint.h"
#include "engine/json_writer.h"
#include "engine/measurements.h"
#include "engine/memory_estimate.h"
#include "engine/param_table.h"
#include "engine/simulation.h"

namespace hopper {

namespace {

constexpr uint32_t kFramesVersion = 1;
constexpr uint32_t kFramesHeaderBytes = 96;
constexpr int kSpaceTimeMaxColumns = 4000;   // wider runs average frames per pixel column
constexpr int kSpaceTimeRowPx = 4;
constexpr int kMeanFieldBoxPx = 8;
constexpr double kImageHeadroom_d0 = 4.0;    // rows shown above the highest free surface

// little-endian encoding, whatever the host
template <class T>
void put(std::string& s, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  unsigned char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  s.append(reinterpret_cast<const char*>(b), sizeof(T));
}

// density_frames.bin, written frame by frame as the run goes (a long run's
// frames need not fit in memory) into a temporary file that is renamed
// into place when complete, as write_file_atomic does for whole files
class FrameFile {
 public:
  FrameFile(const std::string& path, const Measurements& m)
      : path_(path), tmp_(path + ".tmp" + std::to_string(::getpid())) {
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path_ + ": cannot write: " + std::strerror(errno));
    const BoxGrid& g = m.grid();
    std::string h = "HOPDENS1";
    put<uint32_t>(h, kFramesVersion);
    put<uint32_t>(h, kFramesHeaderBytes);
    put<uint32_t>(h, static_cast<uint32_t>(g.cols));
    put<uint32_t>(h, static_cast<uint32_t>(g.rows));
    put<uint32_t>(h, static_cast<uint32_t>(g.axis_col));
    put<uint32_t>(h, static_cast<uint32_t>(m.samples_per_frame()));
    put<double>(h, g.box_cm);
    put<double>(h, g.x0_cm);
    put<double>(h, g.y0_cm);
    put<double>(h, m.frame_interval_s());
    put<double>(h, m.params().d0_cm());
    put<double>(h, m.packing_per_count());
    put<uint64_t>(h, 0);   // frames, patched at the end
    put<uint64_t>(h, 0);   // reserved
    buf_ = h;
  }
  ~FrameFile() {
    if (fd_ >= 0) {
      ::close(fd_);
      ::unlink(tmp_.c_str());
    }
  }
  void add(const Measurements& m) {
    put<double>(buf_, m.frame_time_s());
    for (float v : m.frame()) put<float>(buf_, v);
    ++frames_;
    if (buf_.size() > (1u << 20)) flush();
  }
  void finish() {
    flush();
    std::string n;
    put<uint64_t>(n, frames_);
    if (::pwrite(fd_, n.data(), n.size(), 80) != static_cast<ssize_t>(n.size()) ||
        ::fsync(fd_) != 0)
      fail("cannot flush to disk");
    ::close(fd_);
    fd_ = -1;
    if (::rename(tmp_.c_str(), path_.c_str()) != 0) {
      int e = errno;
      ::unlink(tmp_.c_str());
      throw std::runtime_error(path_ + ": cannot rename into place: " + std::strerror(e));
    }
  }

 private:
  void flush() {
    const char* p = buf_.data();
    size_t left = buf_.size();
    while (left > 0) {
      ssize_t w = ::write(fd_, p, left);
      if (w < 0) {
        if (errno == EINTR) continue;
        fail("write failed");
      }
      p += w;
      left -= static_cast<size_t>(w);
    }
    buf_.clear();
  }
  [[noreturn]] void fail(const char* what) {
    throw std::runtime_error(path_ + ": " + what + ": " + std::strerror(errno));
  }
  std::string path_, tmp_;
  int fd_ = -1;
  std::string buf_;
  uint64_t frames_ = 0;
};

std::string format_duration(double s) {
  char buf[32];
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  } else {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  }
  return buf;
}

// "%.9g" for CSV numbers: enough digits for the data, short lines
std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// the outflow will not change any more without a user's action
bool finished(const Measurements& m) {
  const FlowState s = m.jam().state();
  return s == FlowState::Empty || s == FlowState::Stopped ||
         (s == FlowState::Jammed && !m.params().measure.clear_jams);
}

// rows worth drawing: up to a little above the highest free surface seen
int image_rows(const Measurements& m) {
  const BoxGrid& g = m.grid();
  double top = g.y0_cm;
  for (float s : m.free_surface_cm()) top = std::max(top, static_cast<double>(s));
  top += kImageHeadroom_d0 * m.params().d0_cm();
  return std::clamp(static_cast<int>(std::ceil((top - g.y0_cm) / g.box_cm)), 1, g.rows);
}

// centres per box at hexagonal close packing of d0 disks: the top of the
// images' colour scale, so that images of different runs compare
double dense_count(const Measurements& m) {
  const double b = m.grid().box_cm, d0 = m.params().d0_cm();
  return b * b / (0.5 * std::sqrt(3.0) * d0 * d0);
}

void write_spacetime_png(const std::string& path, const Measurements& m) {
  const SpaceTimePlot& st = m.spacetime();
  const size_t frames = st.all_times_s().size();
  const int rows = image_rows(m);
  const size_t group = (frames + kSpaceTimeMaxColumns - 1) / kSpaceTimeMaxColumns;
  const int cols = static_cast<int>((frames + group - 1) / group);
  std::vector<double> v(static_cast<size_t>(cols) * static_cast<size_t>(rows), 0.0);
  for (int c = 0; c < cols; ++c) {
    const size_t f0 = static_cast<size_t>(c) * group, f1 = std::min(frames, f0 + group);
    for (int r = 0; r < rows; ++r) {
      double s = 0;
      for (size_t f = f0; f < f1; ++f) s += st.all()[f * static_cast<size_t>(st.rows()) + static_cast<size_t>(r)];
      v[static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c)] = s / static_cast<double>(f1 - f0);
    }
  }
  FieldImage fi;
  fi.cols = cols;
  fi.rows = rows;
  fi.values = v.data();
  fi.vmin = 0;
  fi.vmax = dense_count(m);
  fi.map = Colormap::Paper;
  fi.px_x = 1;
  fi.px_y = kSpaceTimeRowPx;
  int w, h;
  std::vector<uint8_t> rgb = render_field(fi, w, h);
  write_png_rgb(path, w, h, rgb.data());
}

void write_mean_field_png(const std::string& path, const Measurements& m) {
  const BoxGrid& g = m.grid();
  const int rows = image_rows(m);
  const std::vector<double> mf = m.mean_field().counts;
  FieldImage fi;
  fi.cols = g.cols;
  fi.rows = rows;
  fi.values = mf.data();
  fi.mask = m.open_fraction().data();
  fi.vmin = 0;
  fi.vmax = dense_count(m);
  fi.map = Colormap::Viridis;
  fi.px_x = fi.px_y = kMeanFieldBoxPx;
  int w, h;
  std::vector<uint8_t> rgb = render_field(fi, w, h);
  write_png_rgb(path, w, h, rgb.data());
}

std::string probe_csv(const Measurements& m) {
  std::string s = "frame,time_s,probe_height_d0,count,packing_fraction\n";
  const auto& t = m.frame_times_s();
  const auto& p = m.probe_series();
  const auto& h = m.probe_heights_d0();
  const double k = m.packing_per_count();
  for (size_t i = 0; i < p.size(); ++i)
    s += std::to_string(i) + "," + num(t[i]) + "," + num(h[i]) + "," + num(p[i]) + "," +
         num(p[i] * k) + "\n";
  return s;
}

std::string spectrum_csv(const Spectrum& sp) {
  std::string s = "f_hz,power_count2_per_hz,fit_power_count2_per_hz,in_fit_band\n";
  for (size_t i = 0; i < sp.f_hz.size(); ++i) {
    const double f = sp.f_hz[i];
    const bool in = sp.fit.ok && f >= sp.fit.fmin_hz * (1 - 1e-9) && f <= sp.fit.fmax_hz * (1 + 1e-9);
    s += num(f) + "," + num(sp.power[i]) + "," + (sp.fit.ok ? num(sp.fit.at(f)) : "nan") + "," +
         (in ? "1" : "0") + "\n";
  }
  return s;
}

std::string jams_csv(const Measurements& m) {
  const double d0 = m.params().d0_cm();
  std::string s =
      "jam,t_last_out_s,t_detected_s,particles_out,particles_in_hopper,arch_particles,"
      "arch_top_d0,kicks,cleared,t_cleared_s,avalanche_before\n";
  const auto& js = m.jam().jams();
  for (size_t i = 0; i < js.size(); ++i) {
    const JamEvent& e = js[i];
    s += std::to_string(i) + "," + num(e.t_last_out_s) + "," + num(e.t_detected_s) + "," +
         std::to_string(e.passed) + "," + std::to_string(e.in_hopper) + "," +
         std::to_string(e.arch_ids.size()) + "," + num(e.arch_top_cm / d0) + "," +
         std::to_string(e.kicks) + "," + (e.cleared ? "1" : "0") + "," +
         (e.cleared ? num(e.t_cleared_s) : "nan") + "," + std::to_string(e.avalanche) + "\n";
  }
  return s;
}

std::string avalanches_csv(const Measurements& m) {
  std::string s = "avalanche,t_start_s,t_end_s,particles,mass_g\n";
  const auto& av = m.jam().avalanches();
  for (size_t i = 0; i < av.size(); ++i)
    s += std::to_string(i) + "," + num(av[i].t_start_s) + "," + num(av[i].t_end_s) + "," +
         std::to_string(av[i].grains) + "," +
         num(static_cast<double>(av[i].grains) * m.mean_grain_mass_g()) + "\n";
  return s;
}

std::string contrast_csv(const ContrastResult& c, double d0) {
  std::string s = "row,y_center_d0,samples,mean_count,sd_count,contrast,poisson,capacity,binomial\n";
  for (const ContrastRow& r : c.per_row)
    s += std::to_string(r.row) + "," + num(r.y_center_cm / d0) + "," + std::to_string(r.samples) +
         "," + num(r.mean) + "," + num(r.sd) + "," + num(r.contrast) + "," + num(r.poisson) + "," +
         num(r.capacity) + "," + num(r.binomial) + "\n";
  return s;
}

std::string mean_field_csv(const Measurements& m) {
  const BoxGrid& g = m.grid();
  const double d0 = m.params().d0_cm(), k = m.packing_per_count();
  const std::vector<double> mf = m.mean_field().counts;
  std::string s = "row,col,x_center_d0,y_center_d0,open_fraction,mean_count,packing_fraction\n";
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * static_cast<size_t>(g.cols) + static_cast<size_t>(c);
      s += std::to_string(r) + "," + std::to_string(c) + "," + num(g.x_center_cm(c) / d0) + "," +
           num(g.y_center_cm(r) / d0) + "," + num(m.open_fraction()[i]) + "," + num(mf[i]) + "," +
           num(mf[i] * k) + "\n";
    }
  return s;
}

// steps between checkpoints (0: none); the option checked before any work
int64_t checkpoint_interval_steps(const Params& p, const RunOptions& o) {
  if (o.checkpoint_every_s == 0) return 0;
  if (!(o.checkpoint_every_s > 0) || !std::isfinite(o.checkpoint_every_s))
    throw UsageError("--checkpoint-every " + std::to_string(o.checkpoint_every_s) +
                     ": allowed: a positive simulated time, s");
  if (o.out_dir.empty()) throw UsageError("--checkpoint-every needs --out DIR to write into");
  if (p.measure.clear_jams)
    std::fprintf(stderr,
                 "hopper: warning: with measure.clear_jams on, a run resumed from a checkpoint "
                 "may clear a jam at another step than the uninterrupted run (the jam detector "
                 "starts afresh)\n");
  return std::max<int64_t>(1, std::llround(o.checkpoint_every_s / p.run.dt_s));
}

}  // namespace

// how the run was started, carried in its checkpoints
std::string run_note(const RunOptions& o) {
  std::string note = "preset=" + o.preset_name + "\n";
  for (const auto& s : o.overrides) note += "set=" + s + "\n";
  return note;
}

std::function<void()> stream_density_frames(const std::string& path, Measurements& m) {
  auto file = std::make_shared<FrameFile>(path, m);
  m.on_frame([file](const Measurements& mm) { file->add(mm); });
  return [file] { file->finish(); };
}

std::vector<std::string> write_measurement_files(const std::string& out_dir,
                                                 const Measurements& m) {
  namespace fs = std::filesystem;
  auto out_path = [&](const char* name) { return (fs::path(out_dir) / name).string(); };
  std::vector<std::string> files;
  auto put_file = [&](const char* name, const std::string& content) {
    write_file_atomic(out_path(name), content);
    files.push_back(name);
  };
  put_file("probe.csv", probe_csv(m));
  put_file("spectrum.csv", spectrum_csv(m.spectrum()));
  put_file("jams.csv", jams_csv(m));
  put_file("avalanches.csv", avalanches_csv(m));
  put_file("contrast_rows.csv", contrast_csv(m.contrast(), m.params().d0_cm()));
  put_file("mean_density.csv", mean_field_csv(m));
  if (m.frames() > 0) {
    write_spacetime_png(out_path("spacetime.png"), m);
    files.push_back("spacetime.png");
    write_mean_field_png(out_path("mean_density.png"), m);
    files.push_back("mean_density.png");
  }
  return files;
}

RunResult run_simulation(const Params& p, const RunOptions& o) {
  namespace fs = std::filesystem;
  if (!(o.duration_s > 0) || o.duration_s > 1e4)
    throw ParamError("--duration " + std::to_string(o.duration_s) +
                     ": out of range; allowed: (0, 10000] s of simulated time");
  const bool write = !o.out_dir.empty();
  // what the engine runs with: the classroom mode's softened contacts and
  // longer time step (params.h), from which steps and frame times follow
  const Params e = effective_params(p);
  const int64_t ck_every = checkpoint_interval_steps(e, o);
  if (write) {
    // a run resuming from the checkpoint in its own directory replaces it
    std::error_code ec;
    const bool own = !o.resume_path.empty() &&
                     fs::equivalent(o.resume_path, fs::path(o.out_dir) / kCheckpointFileName, ec);
    if (own)
      prepare_output_dir(o.out_dir, std::vector<std::string>{"summary.json"}, o.force);
    else
      prepare_output_dir(o.out_dir, "summary.json", o.force);
  }
  auto out_path = [&](const char* name) { return (fs::path(o.out_dir) / name).string(); };

  // refused before anything is allocated (engine/memory_estimate.h)
  check_memory_fits(e, o.duration_s);
  std::unique_ptr<Simulation> fresh;
  if (!o.resume) fresh = std::make_unique<Simulation>(p);
  Simulation& sim = o.resume ? *o.resume : *fresh;
  const int64_t start_step = sim.steps();
  if (o.warnings && sim.time_step_check().warn)
    std::fprintf(stderr, "hopper: warning: %s\n", sim.time_step_check().message.c_str());
  Measurements meas(e);
  if (write) meas.keep_full_spacetime(true);
  std::unique_ptr<FrameFile> frames;
  if (write) {
    frames = std::make_unique<FrameFile>(out_path("density_frames.bin"), meas);
    meas.on_frame([&frames](const Measurements& m) { frames->add(m); });
  }
  // a resumed run goes on to the same end as the run it continues
  const int64_t steps =
      static_cast<int64_t>(std::llround(o.duration_s / e.run.dt_s)) - start_step;
  if (o.resume && steps <= 0)
    throw UsageError("--resume " + o.resume_path + ": the checkpoint is at t = " +
                     std::to_string(sim.time_s()) + " s, not before --duration " +
                     std::to_string(o.duration_s) + " s; give a longer --duration");

  // the state before the first step heads the discharge curve
  const double ke0 = sim.kinetic_energy_erg();
  const int64_t in0 = sim.in_hopper(), passed0 = sim.passed();

  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  double grain_steps = 0;
  RunResult r;
  int64_t frames_seen = 0;
  for (int64_t s = 0; s < steps;) {
    // in_hopper() is the same at the start of every step of a batch
    const double grains = static_cast<double>(sim.in_hopper());
    // every step observed, in batches up to each frame's close
    // (Measurements::advance), and each checkpoint's step
    int64_t room = steps - s;
    if (ck_every > 0) room = std::min(room, ck_every - sim.steps() % ck_every);
    const int64_t done = meas.advance(sim, room);
    grain_steps += grains * static_cast<double>(done);
    const int64_t s0 = s;
    s += done;
    meas.clear_jam(sim);
    if (ck_every > 0 && sim.steps() % ck_every == 0)
      write_file_atomic(out_path(kCheckpointFileName), checkpoint_bytes(sim, run_note(o)));
    if (meas.frames() != frames_seen) {
      frames_seen = meas.frames();
      if (o.until_stopped && finished(meas)) {
        r.stopped_early = true;
        break;
      }
    }
    if (o.progress && ((s0 >> 8) != (s >> 8) || s == steps)) {
      auto now = std::chrono::steady_clock::now();
      if (now - last_print > std::chrono::milliseconds(250) || s == steps) {
        last_print = now;
        double el = std::chrono::duration<double>(now - t0).count();
        double frac = static_cast<double>(s) / static_cast<double>(steps);
        double eta = frac > 0 ? el / frac - el : 0;
        std::fprintf(stderr, "\r  %5.1f%%  t = %.4f s  in hopper %lld  out %lld  %s  %.3g grain-steps/s  ETA %s   ",
                     100 * frac, sim.time_s(), static_cast<long long>(sim.in_hopper()),
                     static_cast<long long>(sim.passed()), to_string(meas.jam().state()),
                     el > 0 ? grain_steps / el : 0.0, format_duration(eta).c_str());
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (o.progress) std::fprintf(stderr, "\n");

  // the figures
  r.steps = sim.steps();
  r.sim_time_s = sim.time_s();
  r.wall_s = wall;
  r.particle_steps_per_s = wall > 0 ? grain_steps / wall : 0;
  r.total = sim.total();
  r.in_hopper = sim.in_hopper();
  r.removed = sim.removed();
  r.passed = sim.passed();
  r.kinetic_energy_erg = sim.kinetic_energy_erg();
  r.frames = meas.frames();
  const RateFit rate = meas.flow_rate();
  const TimeWindow win = meas.window();
  r.flow_rate_per_s = rate.rate_per_s;
  r.flow_rate_err_per_s = rate.err_per_s;
  r.flow_rate_g_per_s = rate.rate_per_s * meas.mean_grain_mass_g();
  r.window_start_s = win.t0_s;
  r.window_end_s = win.t1_s;
  const Spectrum sp = meas.spectrum();
  r.spectrum_ok = sp.fit.ok;
  r.alpha = sp.fit.ok ? sp.fit.alpha : NAN;
  r.alpha_err = sp.fit.ok ? sp.fit.alpha_err : NAN;
  r.fit_fmin_hz = sp.fit.fmin_hz;
  r.fit_fmax_hz = sp.fit.fmax_hz;
  r.fit_decades = sp.fit.decades;
  const ContrastResult con = meas.contrast();
  r.contrast_ok = con.ok;
  r.contrast = con.ok ? con.contrast : NAN;
  r.contrast_poisson = con.ok ? con.poisson : NAN;
  r.contrast_binomial = con.ok ? con.binomial : NAN;
  r.flow_state = to_string(meas.jam().state());
  r.jams = static_cast<int64_t>(meas.jam().jams().size());
  r.kicks = meas.jam().kicks();
  r.avalanches = static_cast<int64_t>(meas.jam().avalanches().size());
  const StagnantSummary st = meas.stagnant();
  r.stagnant = st.stagnant;
  r.stagnant_in_wall_zones = st.in_wall_zones;
  r.remaining = meas.remaining();

  // the files
  if (write) {
    std::string dis = "time_s,particles_out,particles_in_hopper,kinetic_energy_erg\n";
    dis += "0," + std::to_string(passed0) + "," + std::to_string(in0) + "," + num(ke0) + "\n";
    const Discharge& d = meas.discharge();
    for (size_t i = 0; i < d.size(); ++i)
      dis += num(d.t_s()[i]) + "," + std::to_string(d.passed()[i]) + "," +
             std::to_string(d.in_hopper()[i]) + "," + num(d.kinetic_energy_erg()[i]) + "\n";
    auto put_file = [&](const char* name, const std::string& content) {
      write_file_atomic(out_path(name), content);
      r.files.push_back(name);
    };
    put_file("discharge.csv", dis);
    frames->finish();
    r.files.push_back("density_frames.bin");
    put_file("probe.csv", probe_csv(meas));
    put_file("spectrum.csv", spectrum_csv(sp));
    put_file("jams.csv", jams_csv(meas));
    put_file("avalanches.csv", avalanches_csv(meas));
    put_file("contrast_rows.csv", contrast_csv(con, p.d0_cm()));
    put_file("mean_density.csv", mean_field_csv(meas));
    if (meas.frames() > 0) {
      write_spacetime_png(out_path("spacetime.png"), meas);
      r.files.push_back("spacetime.png");
      write_mean_field_png(out_path("mean_density.png"), meas);
      r.files.push_back("mean_density.png");
    }
    put_file("preset.toml", to_toml(p));
    r.files.push_back("summary.json");
  }

  JsonWriter j;
  j.begin_object();
  j.value("program", "hopper");
  j.value("preset", o.preset_name);
  j.begin_array("overrides");
  for (const auto& s : o.overrides) j.value(nullptr, s);
  j.end_array();
  j.begin_object("parameters");
  for (const FieldSpec& f : param_table()) {
    if (f.kind == FieldKind::Text || f.kind == FieldKind::Choice || f.kind == FieldKind::Boolean)
      j.value(f.key, field_to_string(p, f));
    else
      j.value(f.key, field_value(p, f));
  }
  j.end_object();
  j.value("container_width_d0", sim.hopper().width_cm() / p.d0_cm());
  j.value("container_height_d0", sim.hopper().height_cm() / p.d0_cm());
  j.value("time_step_check", sim.time_step_check().message);
  j.value("steps", r.steps);
  if (o.resume) j.value("resumed_from_step", start_step);
  j.value("simulated_time_s", r.sim_time_s);
  j.value("stopped_early", r.stopped_early);
  j.value("particles_total", r.total);
  j.value("particles_in_hopper", r.in_hopper);
  j.value("particles_removed", r.removed);
  j.value("particles_through_outlet", r.passed);
  j.value("flow_rate_per_s", r.flow_rate_per_s);
  j.value("flow_rate_err_per_s", r.flow_rate_err_per_s);
  j.value("flow_rate_g_per_s", r.flow_rate_g_per_s);
  j.value("kinetic_energy_erg", r.kinetic_energy_erg);
  j.begin_object("measurements");
  meas.write_summary(j);
  j.end_object();
  j.begin_array("files");
  for (const auto& f : r.files) j.value(nullptr, f);
  j.end_array();
  j.value("neighbor_list_builds", sim.list_builds());
  j.value("wall_time_s", r.wall_s);
  j.value("particle_steps_per_s", r.particle_steps_per_s);
  j.value("threads", p.run.threads);
  j.end_object();
  r.summary_json = j.str() + "\n";

  // the summary last: its presence marks a complete run
  if (write) write_file_atomic(out_path("summary.json"), r.summary_json);
  return r;
}

}  // namespace hopper
