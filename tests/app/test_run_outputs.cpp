// `hopper run` outputs: every file of docs/outputs.md is written, with the
// documented layout, consistent with the others and with summary.json; PNG
// images decode to the documented sizes; bad measurement settings are
// refused with exit code 2.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/image_png.h"
#include "app/run.h"
#include "engine/colormap.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;

namespace {

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

template <class T>
T read_le(const std::string& s, size_t at) {
  T v;
  std::memcpy(&v, s.data() + at, sizeof(T));   // the test machines are little-endian
  return v;
}

uint32_t read_be32(const std::string& s, size_t at) {
  const auto* b = reinterpret_cast<const unsigned char*>(s.data() + at);
  return (uint32_t{b[0]} << 24) | (uint32_t{b[1]} << 16) | (uint32_t{b[2]} << 8) | b[3];
}

// width and height from a PNG's IHDR, after checking the signature
void png_size(const std::string& png, uint32_t& w, uint32_t& h) {
  ASSERT_GE(png.size(), 24u);
  ASSERT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  ASSERT_EQ(png.substr(12, 4), "IHDR");
  w = read_be32(png, 16);
  h = read_be32(png, 20);
}

// a number after "key": in the JSON text (the first occurrence after the
// object named `within`, or anywhere)
double json_number(const std::string& j, const std::string& key, const std::string& within = "") {
  size_t from = within.empty() ? 0 : j.find("\"" + within + "\": {");
  if (from == std::string::npos) return NAN;
  size_t at = j.find("\"" + key + "\": ", from);
  if (at == std::string::npos) return NAN;
  return std::strtod(j.c_str() + at + key.size() + 4, nullptr);
}

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("hopper-run-outputs-" + std::to_string(::getpid()) + "-" +
                                        std::to_string(counter()++));
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

// a small recirculating hopper for a short time: every output has content
Params small_run() {
  Params p;
  p.particles.count = 200;
  p.run.outflow = Outflow::Recirculate;
  return p;
}

TEST(RunOutputs, EveryFileIsWrittenWithItsLayout) {
  TempDir dir;
  RunOptions o;
  o.duration_s = 0.12;
  o.out_dir = dir.path.string();
  Params p = small_run();
  RunResult r = run_simulation(p, o);
  const int64_t frames = r.frames;
  ASSERT_EQ(frames, r.steps / p.measure.frame_steps);
  ASSERT_GT(frames, 100);

  for (const char* f : {"summary.json", "discharge.csv", "density_frames.bin", "probe.csv",
                        "spectrum.csv", "jams.csv", "avalanches.csv", "contrast_rows.csv",
                        "mean_density.csv", "spacetime.png", "mean_density.png", "preset.toml"})
    EXPECT_TRUE(fs::exists(dir.path / f)) << f;
  for (const auto& e : fs::directory_iterator(dir.path))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << "left over: " << e.path();

  // the density frames: header, then (time, counts) per frame
  const std::string bin = slurp(dir.path / "density_frames.bin");
  ASSERT_GE(bin.size(), 96u);
  EXPECT_EQ(bin.substr(0, 8), "HOPDENS1");
  EXPECT_EQ(read_le<uint32_t>(bin, 8), 1u);
  EXPECT_EQ(read_le<uint32_t>(bin, 12), 96u);
  const uint32_t cols = read_le<uint32_t>(bin, 16), rows = read_le<uint32_t>(bin, 20);
  EXPECT_EQ(read_le<uint32_t>(bin, 24), cols / 2);   // the axis column
  EXPECT_EQ(read_le<uint32_t>(bin, 28), 100u);
  EXPECT_DOUBLE_EQ(read_le<double>(bin, 32), 1.56 * p.d0_cm());
  EXPECT_DOUBLE_EQ(read_le<double>(bin, 56), 100 * p.run.dt_s);
  EXPECT_DOUBLE_EQ(read_le<double>(bin, 64), p.d0_cm());
  EXPECT_EQ(read_le<uint64_t>(bin, 80), static_cast<uint64_t>(frames));
  const size_t frame_bytes = 8 + 4 * static_cast<size_t>(cols) * rows;
  ASSERT_EQ(bin.size(), 96 + frame_bytes * static_cast<size_t>(frames));
  // every frame holds the grains (all but those falling below the outlet,
  // a few d0 of free fall at the outflow rate), at its time
  for (int64_t f : {int64_t{0}, frames / 2, frames - 1}) {
    const size_t at = 96 + frame_bytes * static_cast<size_t>(f);
    EXPECT_NEAR(read_le<double>(bin, at), (f + 1) * 100 * p.run.dt_s, 1e-12);
    double sum = 0;
    for (size_t k = 0; k < static_cast<size_t>(cols) * rows; ++k) sum += read_le<float>(bin, at + 8 + 4 * k);
    EXPECT_LE(sum, 200.0 + 1e-3);
    EXPECT_GT(sum, 150.0);
  }

  // CSVs: one header line with units, one line per frame / bin / row
  auto discharge = lines(slurp(dir.path / "discharge.csv"));
  EXPECT_EQ(discharge[0], "time_s,particles_out,particles_in_hopper,kinetic_energy_erg");
  EXPECT_EQ(static_cast<int64_t>(discharge.size()), 1 + 1 + frames);
  auto probe = lines(slurp(dir.path / "probe.csv"));
  EXPECT_EQ(probe[0], "frame,time_s,probe_height_d0,count,packing_fraction");
  EXPECT_EQ(static_cast<int64_t>(probe.size()), 1 + frames);
  auto spectrum = lines(slurp(dir.path / "spectrum.csv"));
  EXPECT_EQ(spectrum[0], "f_hz,power_count2_per_hz,fit_power_count2_per_hz,in_fit_band");
  EXPECT_GT(spectrum.size(), 10u);
  auto mean = lines(slurp(dir.path / "mean_density.csv"));
  EXPECT_EQ(mean.size(), 1 + static_cast<size_t>(cols) * rows);
  EXPECT_EQ(lines(slurp(dir.path / "jams.csv"))[0].substr(0, 18), "jam,t_last_out_s,t");
  EXPECT_EQ(lines(slurp(dir.path / "avalanches.csv"))[0], "avalanche,t_start_s,t_end_s,particles,mass_g");
  EXPECT_EQ(lines(slurp(dir.path / "contrast_rows.csv"))[0],
            "row,y_center_d0,samples,mean_count,sd_count,contrast,poisson,capacity,binomial");

  // images: one pixel column per frame, 4 px per box row; 8 px per box
  uint32_t w, h;
  png_size(slurp(dir.path / "spacetime.png"), w, h);
  EXPECT_EQ(w, static_cast<uint32_t>(frames));
  EXPECT_EQ(h % 4, 0u);
  EXPECT_LE(h, 4 * rows);
  png_size(slurp(dir.path / "mean_density.png"), w, h);
  EXPECT_EQ(w, 8 * cols);
  EXPECT_EQ(h % 8, 0u);

  // the summary carries the figures and agrees with the result
  const std::string j = slurp(dir.path / "summary.json");
  EXPECT_EQ(j, r.summary_json);
  for (const char* k : {"alpha", "alpha_err", "fit_fmin_hz", "fit_fmax_hz", "fit_decades",
                        "poisson", "binomial", "excess", "jams", "avalanches", "stagnant", "remaining",
                        "flow_rate_poisson_err_per_s", "frame_interval_s", "box_d0"})
    EXPECT_NE(j.find(std::string("\"") + k + "\""), std::string::npos) << k;
  EXPECT_DOUBLE_EQ(json_number(j, "frames", "density"), static_cast<double>(frames));
  EXPECT_DOUBLE_EQ(json_number(j, "flow_rate_per_s"), r.flow_rate_per_s);
  if (r.spectrum_ok) {
    EXPECT_DOUBLE_EQ(json_number(j, "alpha"), r.alpha);
  }
}

TEST(RunOutputs, SameRunSameFiles) {
  TempDir a, b;
  RunOptions o;
  o.duration_s = 0.03;
  o.out_dir = a.path.string();
  run_simulation(small_run(), o);
  o.out_dir = b.path.string();
  Params p = small_run();
  p.run.threads = 2;
  run_simulation(p, o);
  for (const char* f : {"density_frames.bin", "probe.csv", "spectrum.csv", "discharge.csv",
                        "spacetime.png", "mean_density.png", "contrast_rows.csv"})
    EXPECT_EQ(slurp(a.path / f), slurp(b.path / f)) << f;
}

TEST(FieldImage, BlocksTopRowFirstWithTheColormapAndMask) {
  // 2 × 2 field, row 0 at the bottom: values 0, 1 / 0.5, masked
  const double v[4] = {0.0, 1.0, 0.5, 0.7};
  const float mask[4] = {1, 1, 1, 0};
  FieldImage f;
  f.cols = f.rows = 2;
  f.values = v;
  f.mask = mask;
  f.map = Colormap::Viridis;
  f.px_x = 3;
  f.px_y = 2;
  int w, h;
  std::vector<uint8_t> rgb = render_field(f, w, h);
  ASSERT_EQ(w, 6);
  ASSERT_EQ(h, 4);
  auto px = [&](int x, int y) {
    const uint8_t* p = &rgb[(static_cast<size_t>(y) * w + x) * 3];
    return Rgb8{p[0], p[1], p[2]};
  };
  auto same = [](Rgb8 a, Rgb8 b) { return a.r == b.r && a.g == b.g && a.b == b.b; };
  // the image's bottom rows are field row 0
  EXPECT_TRUE(same(px(0, 3), colormap_rgb(Colormap::Viridis, 0.0)));
  EXPECT_TRUE(same(px(5, 2), colormap_rgb(Colormap::Viridis, 1.0)));
  EXPECT_TRUE(same(px(2, 0), colormap_rgb(Colormap::Viridis, 0.5)));
  EXPECT_TRUE(same(px(4, 1), colormap_background(Colormap::Viridis)));
  // and the encoder writes that size
  uint32_t pw, ph;
  png_size(encode_png_rgb(w, h, rgb.data()), pw, ph);
  EXPECT_EQ(pw, 6u);
  EXPECT_EQ(ph, 4u);
  EXPECT_THROW(encode_png_rgb(0, 4, rgb.data()), std::runtime_error);
}

int run_cli(const std::string& args, std::string& err) {
  const std::string errf = (fs::temp_directory_path() / ("hopper-run-err-" + std::to_string(::getpid()))).string();
  const std::string cmd = std::string(HOPPER_EXE) + " " + args + " >/dev/null 2>" + errf;
  const int st = std::system(cmd.c_str());
  err = slurp(errf);
  fs::remove(errf);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

TEST(RunOutputs, BadMeasurementSettingsExitWithCode2) {
  std::string err;
  EXPECT_EQ(run_cli("run --duration 0.001 --set measure.window_start_s=0.2 "
                    "--set measure.window_end_s=0.1 -q",
                    err),
            2);
  EXPECT_NE(err.find("measure.window_end_s"), std::string::npos) << err;
  EXPECT_NE(err.find("allowed"), std::string::npos) << err;
  EXPECT_EQ(run_cli("run --duration 0.001 --set measure.fit_fmin_hz=500 --set measure.fit_fmax_hz=50 -q",
                    err),
            2);
  EXPECT_NE(err.find("measure.fit_fmin_hz"), std::string::npos) << err;
  EXPECT_EQ(run_cli("run --duration 0.001 --set measure.probe_height_d0=-3 -q", err), 2);
  EXPECT_NE(err.find("probe_height_d0"), std::string::npos) << err;
}

}  // namespace

// The fast classroom mode runs the simulated time asked for, on its longer
// step: 1/√s times fewer steps, and frames at the softened step's times.
TEST(RunOutputs, ClassroomModeRunsTheAskedSimulatedTime) {
  TempDir dir;
  RunOptions o;
  o.duration_s = 0.02;
  o.out_dir = dir.path.string();
  Params p = small_run();
  p.run.stiffness_scale = 0.25;   // Δt' = 2 Δt
  const RunResult r = run_simulation(p, o);
  EXPECT_EQ(r.steps, std::llround(o.duration_s / (2 * p.run.dt_s)));
  EXPECT_NEAR(r.sim_time_s, o.duration_s, 2 * p.run.dt_s);   // whole steps of Δt'
  // the probe rows are spaced by frame_steps of the softened step
  const auto rows = lines(slurp(dir.path / "probe.csv"));
  ASSERT_GE(rows.size(), 3u);
  const double t1 = std::strtod(rows[1].substr(rows[1].find(',') + 1).c_str(), nullptr);
  const double t2 = std::strtod(rows[2].substr(rows[2].find(',') + 1).c_str(), nullptr);
  EXPECT_NEAR(t2 - t1, p.measure.frame_steps * 2 * p.run.dt_s, 1e-12);
}
