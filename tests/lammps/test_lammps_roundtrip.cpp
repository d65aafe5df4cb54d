// The LAMMPS bridge end to end, with the real programs: hopper export-lammps
// writes a small discharge (400 grains of the Fig. 1 set-up), lmp runs it on
// one rank and, gzip'd, on two MPI ranks, hopper import-lammps reads the
// dumps back, and the discharge must match hopper's own run of the same
// preset: the same grains, the flow rate within 10% (measured the same way
// on both discharge curves). The runs start from the same state but diverge
// chaotically (different summation orders), so the comparison is
// statistical: the rates of hopper's own runs with seeds 1 to 6 scatter by
// 5% (standard deviation) in this set-up, hence the 10%.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr const char* kPreset = "fig1";
constexpr int kGrains = 400;
constexpr const char* kDuration = "0.25";     // s: most of the 400 grains leave
constexpr double kRateTolerance = 0.10;       // relative, LAMMPS against hopper

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// runs a shell command in `dir`, output to `log`; the exit code
int sh(const std::string& cmd, const fs::path& dir, const std::string& log) {
  std::string full = "cd " + quote(dir.string()) + " && " + cmd + " >" + quote(log) + " 2>&1";
  int st = std::system(full.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// a number of a summary.json, by key
double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  std::regex re("\"" + key + "\": (-?[0-9.eE+-]+)");
  if (!std::regex_search(json, m, re)) {
    ADD_FAILURE() << "no " << key << " in the summary";
    return NAN;
  }
  return std::stod(m[1].str());
}

// the flow rate from a discharge.csv, the same way for both codes: grains
// per second between the times when 10% and when 80% of the N grains had
// passed (interpolated between the frames)
double csv_rate(const fs::path& csv_path, int n) {
  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);
  std::vector<std::pair<double, double>> pts;
  while (std::getline(csv, line)) {
    double t = std::stod(line);
    double out = std::stod(line.substr(line.find(',') + 1));
    pts.emplace_back(t, out);
  }
  auto when = [&](double count) {
    for (size_t i = 1; i < pts.size(); ++i) {
      if (pts[i].second >= count) {
        const auto& a = pts[i - 1];
        const auto& b = pts[i];
        return a.first + (count - a.second) / (b.second - a.second) * (b.first - a.first);
      }
    }
    ADD_FAILURE() << csv_path << ": fewer than " << count << " grains passed";
    return static_cast<double>(NAN);
  };
  const double n1 = 0.1 * n, n2 = 0.8 * n;
  return (n2 - n1) / (when(n2) - when(n1));
}

bool have_lammps() { return fs::exists(HOPPER_LMP) && fs::exists(HOPPER_MPIRUN); }

struct Runs {
  fs::path dir;
  int rc_export = -1, rc_export_gz = -1, rc_np1 = -1, rc_np2 = -1;
  int rc_import1 = -1, rc_import2 = -1, rc_ours = -1;
  std::string log(const std::string& name) const { return slurp(dir / name); }
};

class TempDir {
 public:
  explicit TempDir(const char* tag) {
    std::string t = std::string("/tmp/hopper-lammps-") + tag + "-XXXXXX";
    path = ::mkdtemp(t.data());
  }
  ~TempDir() {
    if (::testing::Test::HasFailure()) {
      std::fprintf(stderr, "files kept in %s\n", path.c_str());
    } else {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  }
  fs::path path;
};

#define REQUIRE_LAMMPS()                                                                       \
  if (!have_lammps())                                                                          \
  GTEST_SKIP() << "lmp or mpirun not found at configure time (" << HOPPER_LMP << ", "         \
               << HOPPER_MPIRUN << "): install Debian's lammps and openmpi-bin"

}  // namespace

TEST(LammpsRoundTrip, DischargeMatchesHoppersOwnRunOnOneAndTwoRanks) {
  REQUIRE_LAMMPS();
  TempDir tmp("roundtrip");
  Runs r;
  r.dir = tmp.path;
  const fs::path& d = r.dir;
  const std::string hopper = quote(HOPPER_EXE);
  const std::string common = std::string(" --preset ") + kPreset + " --particles " +
                             std::to_string(kGrains) + " --duration " + kDuration;
  r.rc_export = sh(hopper + " export-lammps" + common + " --out np1", d, (d / "export1.log").string());
  r.rc_export_gz = sh(hopper + " export-lammps" + common + " --gz --out np2", d,
                      (d / "export2.log").string());
  r.rc_np1 = sh(quote(HOPPER_LMP) + " -in in.hopper -log log.lammps", d / "np1",
                (d / "np1" / "screen.txt").string());
  r.rc_np2 = sh(quote(HOPPER_MPIRUN) + " --allow-run-as-root --oversubscribe -np 2 " +
                    quote(HOPPER_LMP) + " -in in.hopper -log log.lammps",
                d / "np2", (d / "np2" / "screen.txt").string());
  r.rc_import1 = sh(hopper + " import-lammps np1/dump.hopper --preset np1/preset.toml --out imp1",
                    d, (d / "import1.log").string());
  r.rc_import2 = sh(hopper + " import-lammps np2/dump.hopper.gz --preset np2/preset.toml --out imp2",
                    d, (d / "import2.log").string());
  r.rc_ours = sh(hopper + " run --preset " + kPreset + " --set particles.count=" +
                     std::to_string(kGrains) + " --duration " + kDuration + " --out ours -q",
                 d, (d / "ours.log").string());

  // every program succeeded, LAMMPS on the ranks asked for
  ASSERT_EQ(r.rc_export, 0) << r.log("export1.log");
  ASSERT_EQ(r.rc_export_gz, 0) << r.log("export2.log");
  ASSERT_EQ(r.rc_np1, 0) << r.log("np1/screen.txt");
  ASSERT_EQ(r.rc_np2, 0) << r.log("np2/screen.txt");
  ASSERT_EQ(r.rc_import1, 0) << r.log("import1.log");
  ASSERT_EQ(r.rc_import2, 0) << r.log("import2.log");
  ASSERT_EQ(r.rc_ours, 0) << r.log("ours.log");
  EXPECT_NE(r.log("np1/screen.txt").find("on 1 procs"), std::string::npos);
  EXPECT_NE(r.log("np2/screen.txt").find("on 2 procs"), std::string::npos);
  EXPECT_TRUE(fs::exists(d / "np2" / "dump.hopper.gz"));

  // the outputs of hopper run exist for the imports too
  for (const char* run : {"imp1", "imp2", "ours"})
    for (const char* f : {"discharge.csv", "summary.json", "preset.toml", "density_frames.bin",
                          "probe.csv", "spectrum.csv", "spacetime.png", "mean_density.png"})
      EXPECT_TRUE(fs::exists(d / run / f)) << run << "/" << f;
  // the same density frames: as many, of the same grid
  for (const char* run : {"imp1", "imp2"})
    EXPECT_EQ(fs::file_size(d / run / "density_frames.bin"),
              fs::file_size(d / "ours" / "density_frames.bin"))
        << run;

  // the same grains, the same flow
  const std::string ours = r.log("ours/summary.json");
  const double total = json_number(ours, "particles_total");
  const double out_h = json_number(ours, "particles_through_outlet");
  const double rate = csv_rate(d / "ours" / "discharge.csv", kGrains);
  ASSERT_EQ(total, kGrains);
  ASSERT_GT(rate, 0);
  std::printf("hopper:      %.1f grains/s, %.0f through the outlet\n", rate, out_h);
  for (const char* run : {"imp1", "imp2"}) {
    const std::string s = r.log(std::string(run) + "/summary.json");
    EXPECT_EQ(json_number(s, "particles_total"), total) << run;
    EXPECT_NE(s.find("\"complete\": true"), std::string::npos) << run;
    EXPECT_GT(json_number(s, "flow_rate_per_s"), 0) << run;
    const double rl = csv_rate(d / run / "discharge.csv", kGrains);
    const double out_l = json_number(s, "particles_through_outlet");
    std::printf("LAMMPS %s: %.1f grains/s, %.0f through the outlet\n", run, rl, out_l);
    EXPECT_NEAR(rl, rate, kRateTolerance * rate)
        << run << ": LAMMPS " << rl << " grains/s against hopper's " << rate;
    // a dump frame every measure.frame_steps = 100 steps from step 0
    EXPECT_EQ(json_number(s, "frames"), std::floor(0.25 / 3.3e-6 / 100) + 1) << run;
    EXPECT_GT(out_l, 0.5 * kGrains) << run;
    EXPECT_NEAR(out_l, out_h, 0.15 * out_h) << run;
  }
}

TEST(LammpsRoundTrip, GateHoldsTheGrainsUntilItIsDeleted) {
  REQUIRE_LAMMPS();
  TempDir tmp("gate");
  const fs::path& d = tmp.path;
  const std::string hopper = quote(HOPPER_EXE);
  ASSERT_EQ(sh(hopper + " export-lammps --preset fig1 --particles 300 --set hopper.gate_closed=true"
                        " --settle 0.15 --duration 0.05 --out gate",
               d, (d / "export.log").string()),
            0)
      << slurp(d / "export.log");
  ASSERT_EQ(sh(quote(HOPPER_LMP) + " -in in.hopper -log log.lammps", d / "gate",
               (d / "gate" / "screen.txt").string()),
            0)
      << slurp(d / "gate" / "screen.txt");
  ASSERT_EQ(sh(hopper + " import-lammps gate/dump.hopper --preset gate/preset.toml --out imp", d,
               (d / "import.log").string()),
            0)
      << slurp(d / "import.log");
  // discharge.csv: nothing leaves while the gate is closed (0.15 s), grains
  // leave after it is deleted
  std::ifstream csv(d / "imp" / "discharge.csv");
  std::string line;
  std::getline(csv, line);
  double out_closed = -1, out_end = -1;
  while (std::getline(csv, line)) {
    double t = std::stod(line);
    double out = std::stod(line.substr(line.find(',') + 1));
    if (t <= 0.15) out_closed = out;
    out_end = out;
  }
  EXPECT_EQ(out_closed, 0);
  EXPECT_GT(out_end, 10);
  // and the gate grains (type 3) are in the first frame, not in the last
  const std::string dump = slurp(d / "gate" / "dump.hopper");
  const size_t last = dump.rfind("ITEM: TIMESTEP");
  EXPECT_TRUE(std::regex_search(dump.substr(0, last), std::regex("\n[0-9]+ 3 ")));
  EXPECT_EQ(std::regex_search(dump.substr(last), std::regex("\n[0-9]+ 3 ")), false);
}

TEST(LammpsRoundTrip, ContinuedRunImportsAsOne) {
  REQUIRE_LAMMPS();
  TempDir tmp("continue");
  const fs::path& d = tmp.path;
  const std::string hopper = quote(HOPPER_EXE);
  ASSERT_EQ(sh(hopper + " export-lammps --preset fig1 --particles 300 --duration 0.06 --out x", d,
               (d / "export.log").string()),
            0)
      << slurp(d / "export.log");
  // 0.06 s (18182 steps), saved; then 6000 steps more from the saved state
  ASSERT_EQ(sh(quote(HOPPER_LMP) + " -in in.hopper -log log1 -var save 1", d / "x",
               (d / "x" / "screen1.txt").string()),
            0)
      << slurp(d / "x" / "screen1.txt");
  const std::string header = slurp(d / "x" / "final.data").substr(0, 200);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(header, m, std::regex("timestep = ([0-9]+)"))) << header;
  ASSERT_EQ(m[1].str(), "18182");
  ASSERT_EQ(sh(quote(HOPPER_LMP) +
                   " -in in.hopper -log log2 -var data_file final.data -var start_step 18182"
                   " -var run_steps 6000 -var dump_file dump.part2",
               d / "x", (d / "x" / "screen2.txt").string()),
            0)
      << slurp(d / "x" / "screen2.txt");
  // both dumps, given in either order, read as one run
  ASSERT_EQ(sh(hopper + " import-lammps x/dump.part2 x/dump.hopper --preset x/preset.toml --out imp",
               d, (d / "import.log").string()),
            0)
      << slurp(d / "import.log");
  const std::string s = slurp(d / "imp" / "summary.json");
  EXPECT_EQ(json_number(s, "frames"), 182 + 60) << s;   // steps 0..18100, then 18200..24100
  EXPECT_EQ(json_number(s, "steps"), 24100);
  // the discharge never goes back
  std::ifstream csv(d / "imp" / "discharge.csv");
  std::string line;
  std::getline(csv, line);
  double last_t = -1, last_out = -1;
  int rows = 0;
  while (std::getline(csv, line)) {
    double t = std::stod(line);
    double out = std::stod(line.substr(line.find(',') + 1));
    EXPECT_GT(t, last_t);
    EXPECT_GE(out, last_out) << "at t = " << t;
    last_t = t;
    last_out = out;
    ++rows;
  }
  EXPECT_EQ(rows, 242);
  EXPECT_GT(last_out, 0);
}
