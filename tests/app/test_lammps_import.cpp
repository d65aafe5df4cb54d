// The dump reader and import-lammps on hand-written dumps: columns in any
// order, scaled coordinates, several files, gzip, and every kind of bad or
// cut-off input, which must name the file and line and keep what was read.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/lammps_import.h"
#include "app/preset_io.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/hopper-lammps-import-XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& s) const { return path_ / s; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

struct Atom {
  int64_t id;
  int type;
  double x, y, vx, vy, r;
};

// one frame of `dump custom` text with the columns in the order given
std::string frame(int64_t step, const std::vector<Atom>& atoms, const std::vector<std::string>& cols,
                  bool with_time = false, double dt = 1e-5) {
  std::ostringstream s;
  s.precision(17);
  if (with_time) s << "ITEM: TIME\n" << static_cast<double>(step) * dt << "\n";
  s << "ITEM: TIMESTEP\n" << step << "\nITEM: NUMBER OF ATOMS\n" << atoms.size()
    << "\nITEM: BOX BOUNDS ff mm pp\n-2 2\n-1 10\n-0.05 0.05\nITEM: ATOMS";
  for (const auto& c : cols) s << " " << c;
  s << "\n";
  for (const auto& a : atoms) {
    for (size_t k = 0; k < cols.size(); ++k) {
      const std::string& c = cols[k];
      if (k) s << " ";
      if (c == "id") s << a.id;
      else if (c == "type") s << a.type;
      else if (c == "x") s << a.x;
      else if (c == "y") s << a.y;
      else if (c == "xs") s << (a.x + 2) / 4;
      else if (c == "ys") s << (a.y + 1) / 11;
      else if (c == "vx") s << a.vx;
      else if (c == "vy") s << a.vy;
      else if (c == "radius") s << a.r;
      else if (c == "diameter") s << 2 * a.r;
      else s << 7;  // a column the reader does not use
    }
    s << "\n";
  }
  return s.str();
}

std::vector<Atom> atoms_at(int64_t step, int n) {
  std::vector<Atom> v;
  for (int i = 0; i < n; ++i)
    v.push_back({i + 1, 1, -1.0 + 0.1 * i, 5.0 - 0.001 * static_cast<double>(step) - 0.2 * i,
                 0.25 * i, -1.0 - i, 0.05 + 0.001 * i});
  v.push_back({n + 1, 2, 1.5, 0.5, 0, 0, 0.05});  // a wall grain
  return v;
}

std::vector<DumpFrame> read_all(const std::vector<std::string>& files) {
  DumpReader r(files);
  std::vector<DumpFrame> out;
  DumpFrame f;
  while (r.next(f)) out.push_back(f);
  return out;
}

// A preset matching the hand-written dumps: 4 flowing grains of density 2.5,
// time step 1e-5 s, removal 4 d0 = 0.4 cm below the outlet.
Params small_preset() {
  Params p = load_preset("fig1");
  apply_override(p, "particles.count=4");
  apply_override(p, "run.dt_s=1e-5");
  return p;
}

}  // namespace

TEST(DumpReader, ColumnsInAnyOrder) {
  TempDir d;
  const std::vector<std::string> cols = {"radius", "vy", "y", "c_extra", "type", "x", "id", "vx"};
  write(d / "dump", frame(0, atoms_at(0, 4), cols) + frame(100, atoms_at(100, 4), cols));
  auto frames = read_all({(d / "dump").string()});
  ASSERT_EQ(frames.size(), 2u);
  const auto want = atoms_at(100, 4);
  const DumpFrame& f = frames[1];
  EXPECT_EQ(f.timestep, 100);
  EXPECT_FALSE(f.has_time);
  ASSERT_EQ(f.size(), want.size());
  ASSERT_TRUE(f.has_velocity());
  ASSERT_TRUE(f.has_radius());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(f.id[i], want[i].id);
    EXPECT_EQ(f.type[i], want[i].type);
    EXPECT_DOUBLE_EQ(f.x[i], want[i].x);
    EXPECT_DOUBLE_EQ(f.y[i], want[i].y);
    EXPECT_DOUBLE_EQ(f.vx[i], want[i].vx);
    EXPECT_DOUBLE_EQ(f.vy[i], want[i].vy);
    EXPECT_DOUBLE_EQ(f.radius[i], want[i].r);
  }
  EXPECT_DOUBLE_EQ(f.box[2], -1.0);
  EXPECT_DOUBLE_EQ(f.box[3], 10.0);
}

TEST(DumpReader, ScaledCoordinatesAndDiameter) {
  TempDir d;
  write(d / "dump", frame(0, atoms_at(0, 3), {"id", "type", "xs", "ys", "diameter"}));
  auto frames = read_all({(d / "dump").string()});
  ASSERT_EQ(frames.size(), 1u);
  const auto want = atoms_at(0, 3);
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(frames[0].x[i], want[i].x, 1e-12);
    EXPECT_NEAR(frames[0].y[i], want[i].y, 1e-12);
    EXPECT_NEAR(frames[0].radius[i], want[i].r, 1e-15);
  }
  EXPECT_FALSE(frames[0].has_velocity());
}

TEST(DumpReader, MissingRequiredColumnNamesItAndTheLine) {
  TempDir d;
  write(d / "dump", frame(0, atoms_at(0, 2), {"id", "x", "y", "vx", "vy"}));
  try {
    read_all({(d / "dump").string()});
    FAIL() << "a dump without a type column was accepted";
  } catch (const DumpError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find((d / "dump").string() + ":9:"), std::string::npos) << m;
    EXPECT_NE(m.find("type"), std::string::npos) << m;
    EXPECT_NE(m.find("required: id, type"), std::string::npos) << m;
    EXPECT_EQ(e.line, 9);
    EXPECT_FALSE(e.truncated);
  }
}

TEST(DumpReader, TruncatedLastFrameKeepsTheFramesBefore) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  std::string full = frame(0, atoms_at(0, 4), cols) + frame(100, atoms_at(100, 4), cols);
  std::string third = frame(200, atoms_at(200, 4), cols);
  // the third frame stops after its header and two atom lines
  size_t cut = third.find("ITEM: ATOMS");
  cut = third.find('\n', cut) + 1;
  cut = third.find('\n', cut) + 1;
  cut = third.find('\n', cut) + 1;
  write(d / "dump", full + third.substr(0, cut));
  DumpReader r({(d / "dump").string()});
  DumpFrame f;
  ASSERT_TRUE(r.next(f));
  ASSERT_TRUE(r.next(f));
  EXPECT_EQ(f.timestep, 100);
  try {
    r.next(f);
    FAIL() << "a cut-off frame was accepted";
  } catch (const DumpError& e) {
    EXPECT_TRUE(e.truncated);
    const std::string m = e.what();
    EXPECT_NE(m.find("timestep 200"), std::string::npos) << m;
    EXPECT_NE(m.find("after 2 of its 5 atoms"), std::string::npos) << m;
    // 2 frames of 9 header lines and 5 atoms, 9 header lines, 2 atoms: line 40
    EXPECT_EQ(e.line, 2 * 14 + 9 + 2 + 1);
  }
  EXPECT_EQ(r.frames_read(), 2);
}

TEST(DumpReader, LineCutInTheMiddleIsATruncation) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  std::string text = frame(0, atoms_at(0, 4), cols);
  write(d / "dump", text.substr(0, text.size() - 4));
  try {
    read_all({(d / "dump").string()});
    FAIL() << "a line without its end was accepted";
  } catch (const DumpError& e) {
    EXPECT_TRUE(e.truncated);
    EXPECT_EQ(e.line, 14);
  }
}

TEST(DumpReader, BadNumberAndBadItemNameTheLine) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  std::string text = frame(0, atoms_at(0, 2), cols);
  // the first atom line is "1 1 -1 5"
  size_t at = text.find("\n1 1 -1 5\n");
  ASSERT_NE(at, std::string::npos);
  std::string bad = text;
  bad.replace(at, 10, "\n1 1 -1q 5\n");
  write(d / "bad_number", bad);
  try {
    read_all({(d / "bad_number").string()});
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(std::string(e.what()).find("column 'x' holds '-1q'"), std::string::npos) << e.what();
    EXPECT_EQ(e.line, 10);
    EXPECT_FALSE(e.truncated);
  }
  std::string item = text;
  item.replace(item.find("ITEM: NUMBER OF ATOMS"), 21, "ITEM: NUMBER OF BEANS");
  write(d / "bad_item", item);
  try {
    read_all({(d / "bad_item").string()});
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown dump item 'ITEM: NUMBER OF BEANS'"),
              std::string::npos)
        << e.what();
    EXPECT_EQ(e.line, 3);
  }
  write(d / "not_a_dump", "hello\nworld\n");
  EXPECT_THROW(read_all({(d / "not_a_dump").string()}), DumpError);
  EXPECT_THROW(read_all({(d / "missing").string()}), DumpError);
}

TEST(DumpReader, FewerAtomLinesThanAnnouncedBeforeTheNextFrame) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  std::string a = frame(0, atoms_at(0, 4), cols);
  // announce one atom more than the frame holds
  a.replace(a.find("\n5\n"), 3, "\n6\n");
  write(d / "dump", a + frame(100, atoms_at(100, 4), cols));
  try {
    read_all({(d / "dump").string()});
    FAIL();
  } catch (const DumpError& e) {
    EXPECT_NE(std::string(e.what()).find("has 5 atom lines, but ITEM: NUMBER OF ATOMS says 6"),
              std::string::npos)
        << e.what();
    EXPECT_FALSE(e.truncated);
  }
}

TEST(DumpReader, SeveralFilesInTimestepOrderRepeatsSkipped) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  // one file per frame, named so that their text order is not their time order
  write(d / "dump.1000", frame(1000, atoms_at(1000, 2), cols));
  write(d / "dump.200", frame(200, atoms_at(200, 2), cols));
  // a restarted run's file that repeats step 200 and goes on
  write(d / "dump.restart", frame(200, atoms_at(200, 2), cols) + frame(300, atoms_at(300, 2), cols));
  DumpReader r({(d / "dump.1000").string(), (d / "dump.200").string(), (d / "dump.restart").string()});
  std::vector<int64_t> steps;
  DumpFrame f;
  while (r.next(f)) steps.push_back(f.timestep);
  EXPECT_EQ(steps, (std::vector<int64_t>{200, 300, 1000}));
  EXPECT_EQ(r.frames_skipped(), 1);
  EXPECT_EQ(r.files().back(), (d / "dump.1000").string());
}

TEST(DumpReader, GzipGivesTheSameFrames) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  const std::string text = frame(0, atoms_at(0, 5), cols, true) + frame(100, atoms_at(100, 5), cols, true);
  write(d / "dump", text);
  gzFile gz = gzopen((d / "dump.gz").c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, text.data(), static_cast<unsigned>(text.size())), static_cast<int>(text.size()));
  gzclose(gz);
  auto plain = read_all({(d / "dump").string()});
  auto packed = read_all({(d / "dump.gz").string()});
  ASSERT_EQ(plain.size(), 2u);
  ASSERT_EQ(packed.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(packed[k].timestep, plain[k].timestep);
    EXPECT_TRUE(packed[k].has_time);
    EXPECT_DOUBLE_EQ(packed[k].time_s, plain[k].time_s);
    EXPECT_EQ(packed[k].x, plain[k].x);
    EXPECT_EQ(packed[k].vy, plain[k].vy);
  }
  // a compressed stream cut short is a truncation
  const std::string gzt = slurp(d / "dump.gz");
  write(d / "cut.gz", gzt.substr(0, gzt.size() / 2));
  try {
    read_all({(d / "cut.gz").string()});
    FAIL() << "a cut-off gzip stream was accepted";
  } catch (const DumpError& e) {
    EXPECT_TRUE(e.truncated) << e.what();
  }
}

TEST(ImportLammps, DischargeFromTheFrames) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  // 4 grains; grain 4 is below the removal line at step 100, grain 3 gone
  // (evaporated) at step 200
  auto a0 = atoms_at(0, 4), a1 = atoms_at(0, 4), a2 = atoms_at(0, 4);
  a1[3].y = -0.5;
  a2.erase(a2.begin() + 2, a2.begin() + 4);
  write(d / "dump", frame(0, a0, cols, true) + frame(100, a1, cols, true) + frame(200, a2, cols, true));
  LammpsImportOptions o;
  o.dumps = {(d / "dump").string()};
  o.out_dir = (d / "out").string();
  LammpsImportResult r = import_lammps(small_preset(), o);
  EXPECT_EQ(r.frames, 3);
  EXPECT_EQ(r.total, 4);
  EXPECT_EQ(r.in_hopper, 2);
  EXPECT_EQ(r.passed, 2);
  EXPECT_DOUBLE_EQ(r.sim_time_s, 200 * 1e-5);
  // kinetic energy of the two grains left, spheres of density 2.5
  double ke = 0;
  for (int i = 0; i < 2; ++i) {
    double m = 2.5 * 4.0 / 3.0 * M_PI * std::pow(a2[i].r, 3);
    ke += 0.5 * m * (a2[i].vx * a2[i].vx + a2[i].vy * a2[i].vy);
  }
  EXPECT_NEAR(r.kinetic_energy_erg, ke, 1e-12 * ke);
  const std::string csv = slurp(d / "out" / "discharge.csv");
  EXPECT_NE(csv.find("time_s,particles_out,particles_in_hopper,kinetic_energy_erg\n0,0,4,"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("\n0.001,1,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n0.002,2,2,"), std::string::npos) << csv;
  // the files of hopper run
  for (const char* f : {"summary.json", "preset.toml", "density_frames.bin", "probe.csv",
                        "spectrum.csv", "jams.csv", "avalanches.csv", "contrast_rows.csv",
                        "mean_density.csv", "spacetime.png", "mean_density.png"})
    EXPECT_TRUE(fs::exists(d / "out" / f)) << f;
  // two density frames of the 4 grains' boxes after the first frame
  const std::string probe = slurp(d / "out" / "probe.csv");
  EXPECT_EQ(std::count(probe.begin(), probe.end(), '\n'), 1 + 2) << probe;
}

TEST(ImportLammps, TruncatedDumpWritesWhatWasReadThenFails) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  std::string text = frame(0, atoms_at(0, 4), cols) + frame(100, atoms_at(100, 4), cols);
  std::string last = frame(200, atoms_at(200, 4), cols);
  write(d / "dump", text + last.substr(0, last.size() - 30));
  LammpsImportOptions o;
  o.dumps = {(d / "dump").string()};
  o.out_dir = (d / "out").string();
  try {
    import_lammps(small_preset(), o);
    FAIL() << "a truncated dump was accepted";
  } catch (const DumpError& e) {
    EXPECT_TRUE(e.truncated);
  }
  // the two complete frames are in the outputs
  const std::string csv = slurp(d / "out" / "discharge.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;
  const std::string summary = slurp(d / "out" / "summary.json");
  EXPECT_NE(summary.find("\"complete\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"frames\": 2"), std::string::npos) << summary;

  // and with --allow-truncated the same is a warning
  o.force = true;
  o.allow_truncated = true;
  LammpsImportResult r = import_lammps(small_preset(), o);
  EXPECT_EQ(r.frames, 2);
  EXPECT_TRUE(r.truncated);
  EXPECT_NE(r.stopped_by.find("cut off"), std::string::npos) << r.stopped_by;
}

TEST(ImportLammps, DumpOfAnotherPresetIsRefused) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  write(d / "dump", frame(0, atoms_at(0, 6), cols));
  LammpsImportOptions o;
  o.dumps = {(d / "dump").string()};
  o.out_dir = (d / "out").string();
  try {
    import_lammps(small_preset(), o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("particles.count = 4"), std::string::npos) << e.what();
  }
  // a time step that does not match the dump's ITEM: TIME
  write(d / "dump2", frame(0, atoms_at(0, 4), cols, true) + frame(100, atoms_at(0, 4), cols, true, 2e-5));
  o.dumps = {(d / "dump2").string()};
  o.out_dir = (d / "out2").string();
  try {
    import_lammps(small_preset(), o);
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("run.dt_s"), std::string::npos) << e.what();
  }
}

TEST(ImportLammps, CommandLineExitCodes) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  std::string last = frame(100, atoms_at(100, 4), cols);
  write(d / "dump", frame(0, atoms_at(0, 4), cols) + last.substr(0, last.size() - 10));
  write(d / "preset.toml", "base = \"fig1\"\n[particles]\ncount = 4\n[run]\ndt_s = 1e-5\n");
  auto run = [&](const std::string& args) {
    std::string cmd = std::string(HOPPER_EXE) + " import-lammps " + args + " >" +
                      (d / "out.txt").string() + " 2>" + (d / "err.txt").string();
    int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  const std::string base = (d / "dump").string() + " --preset " + (d / "preset.toml").string();
  EXPECT_EQ(run(base + " --out " + (d / "o1").string()), 2);
  const std::string err = slurp(d / "err.txt");
  EXPECT_NE(err.find((d / "dump").string() + ":"), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(d / "o1" / "discharge.csv"));
  EXPECT_EQ(run(base + " --out " + (d / "o2").string() + " --allow-truncated -q"), 0);
  EXPECT_EQ(run(base + " --out " + (d / "o2").string() + " --allow-truncated -q"), 2)
      << "an output directory with results was overwritten without --force";
  EXPECT_EQ(run((d / "nothing").string() + " --preset fig1 --out " + (d / "o3").string()), 2);
}

TEST(ImportLammps, DumpsFinerThanAFrameAreAveraged) {
  // a dump every 10 steps and density frames of 100 steps: 10 samples a frame
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y", "vx", "vy", "radius"};
  std::string text;
  for (int64_t step = 0; step <= 300; step += 10) text += frame(step, atoms_at(step, 4), cols);
  write(d / "dump", text);
  LammpsImportOptions o;
  o.dumps = {(d / "dump").string()};
  o.out_dir = (d / "out").string();
  LammpsImportResult r = import_lammps(small_preset(), o);
  EXPECT_EQ(r.frames, 31);
  EXPECT_EQ(r.density_frames, 3);
  const std::string summary = slurp(d / "out" / "summary.json");
  EXPECT_NE(summary.find("\"samples_per_frame\": 10"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"dump_interval_steps\": 10"), std::string::npos) << summary;
  // the discharge curve: the first frame, then one point per density frame
  const std::string csv = slurp(d / "out" / "discharge.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 1 + 3) << csv;
  EXPECT_NE(csv.find("\n0.003,0,4,"), std::string::npos) << csv;
}

TEST(ImportLammps, UnevenFramesStopTheMeasurementWithTheLine) {
  TempDir d;
  const std::vector<std::string> cols = {"id", "type", "x", "y"};
  write(d / "dump", frame(0, atoms_at(0, 4), cols) + frame(100, atoms_at(100, 4), cols) +
                        frame(200, atoms_at(200, 4), cols) + frame(400, atoms_at(400, 4), cols));
  LammpsImportOptions o;
  o.dumps = {(d / "dump").string()};
  o.out_dir = (d / "out").string();
  try {
    import_lammps(small_preset(), o);
    FAIL() << "a missing frame went unnoticed";
  } catch (const DumpError& e) {
    EXPECT_EQ(e.line, 3 * 14 + 1);
    EXPECT_NE(std::string(e.what()).find("timestep 400 follows 200"), std::string::npos) << e.what();
    EXPECT_FALSE(e.truncated);
  }
  // the three frames before are measured and written
  const std::string csv = slurp(d / "out" / "discharge.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 3) << csv;
}
