// Sweeps: the grid of runs, the checks before the first run, resuming,
// and each run reproduced on its own by its `hopper run` command line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/sweep.h"
#include "engine/memory_estimate.h"
#include "engine/params.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;
using hopper::test::quote;

namespace {

struct Exec {
  int rc = -1;
  std::string out, err;
};

Exec shell(const std::string& cmd, const fs::path& scratch) {
  const fs::path out = scratch / "stdout.txt", err = scratch / "stderr.txt";
  int status = std::system((cmd + " >" + quote(out.string()) + " 2>" + quote(err.string())).c_str());
  Exec e;
  e.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.out = slurp(out);
  e.err = slurp(err);
  return e;
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "hopper-sweep-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string f; std::getline(in, f, sep);) out.push_back(f);
  return out;
}

// a sweep over a hopper small enough to run in milliseconds
SweepSpec small_sweep(const fs::path& dir) {
  std::ofstream(dir / "tiny.toml") << "base = \"fig1\"\n[particles]\ncount = 60\n";
  SweepSpec s;
  s.preset = (dir / "tiny.toml").string();
  s.sets = {"outlet_d0=4:5:1", "contact.mu=0.5"};
  s.repeat = 2;
  s.jobs = 2;
  s.duration_s = 0.004;
  s.out_dir = (dir / "sweep").string();
  s.program = HOPPER_EXE;
  return s;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(SweepSet, RangesListsAndSingleValues) {
  SweepAxis a = parse_sweep_set("outlet_d0=4:12:1");
  EXPECT_EQ(a.key, "hopper.outlet_d0");
  EXPECT_EQ(a.values, (std::vector<std::string>{"4", "5", "6", "7", "8", "9", "10", "11", "12"}));
  // decimal steps land on the decimal values, end included
  EXPECT_EQ(parse_sweep_set("mu=0.1:0.3:0.1").values,
            (std::vector<std::string>{"0.1", "0.2", "0.3"}));
  EXPECT_EQ(parse_sweep_set("theta_deg=30:10:-10").values,
            (std::vector<std::string>{"30", "20", "10"}));
  EXPECT_EQ(parse_sweep_set("particles.count=100:300:100").values,
            (std::vector<std::string>{"100", "200", "300"}));
  EXPECT_EQ(parse_sweep_set("run.outflow=discharge,recirculate").values,
            (std::vector<std::string>{"discharge", "recirculate"}));
  EXPECT_EQ(parse_sweep_set("roughness=0.2").values, std::vector<std::string>{"0.2"});
}

TEST(SweepSet, BadSpecsNameTheKeyAndTheRange) {
  EXPECT_NE(error_of([] { parse_sweep_set("outlet=4:12:1"); }).find("did you mean 'hopper.outlet_d0'"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("outlet_d0=4:12"); }).find("from:to:step"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("outlet_d0=4:12:0"); }).find("does not lead"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("outlet_d0=12:4:1"); }).find("does not lead"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("outlet_d0=100:300:50"); }).find("[1, 200] d0"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("particles.count=1:2:0.5"); }).find("integers"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("outlet_d0=1:100000:1"); }).find("at most"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("run.outflow=0:1:1"); }).find("list the values"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("mu=0.1,,0.2"); }).find("empty value"),
            std::string::npos);
  EXPECT_NE(error_of([] { parse_sweep_set("mu=abc:1:0.1"); }).find("not a number"),
            std::string::npos);
}

TEST(SweepPlan, PointsRepeatsAndUpFrontChecks) {
  TempDir dir;
  SweepSpec s = small_sweep(dir.path());
  s.sets = {"outlet_d0=4:6:1", "mu=0,0.5"};
  s.repeat = 3;
  SweepPlan plan = plan_sweep(s);
  EXPECT_EQ(plan.points, 6u);
  ASSERT_EQ(plan.runs.size(), 18u);
  // the last axis varies fastest; repeats take consecutive seeds
  EXPECT_EQ(plan.runs[0].sets,
            (std::vector<std::string>{"hopper.outlet_d0=4", "contact.mu=0", "particles.seed=1"}));
  EXPECT_EQ(plan.runs[2].sets,
            (std::vector<std::string>{"hopper.outlet_d0=4", "contact.mu=0", "particles.seed=3"}));
  EXPECT_EQ(plan.runs[3].sets,
            (std::vector<std::string>{"hopper.outlet_d0=4", "contact.mu=0.5", "particles.seed=1"}));
  EXPECT_EQ(plan.runs[17].name, "p005-r02");
  EXPECT_EQ(plan.runs[17].dir, (fs::path(s.out_dir) / "runs" / "p005-r02").string());

  // a point that breaks a cross-field rule is found before anything runs
  s.sets = {"hopper.width_d0=12", "outlet_d0=4:12:4"};
  std::string m = error_of([&] { plan_sweep(s); });
  EXPECT_NE(m.find("p002"), std::string::npos) << m;
  EXPECT_NE(m.find("hopper.outlet_d0=12"), std::string::npos) << m;
  EXPECT_NE(m.find("do not fit"), std::string::npos) << m;
  // a time step too long for some point
  s.sets = {"run.dt_s=1e-6,1e-4"};
  m = error_of([&] { plan_sweep(s); });
  EXPECT_NE(m.find("run.dt_s=1e-4"), std::string::npos) << m;
  EXPECT_NE(m.find("t_c/5"), std::string::npos) << m;
  // seeds chosen twice
  s.sets = {"particles.seed=1:3:1"};
  EXPECT_NE(error_of([&] { plan_sweep(s); }).find("the repeats choose the seeds"),
            std::string::npos);
  // hostile sizes
  s.repeat = 1;
  s.sets = {"particles.count=1:1000:1", "outlet_d0=1:200:1"};
  EXPECT_NE(error_of([&] { plan_sweep(s); }).find("allowed: at most 100000"), std::string::npos);
  {
    // enough of the largest runs side by side to exceed this machine
    SweepSpec big = s;
    big.sets = {"particles.count=5000000", "polydispersity=0"};
    big.duration_s = 0.01;
    Params p;
    p.particles.count = 5000000;
    p.particles.polydispersity = 0;
    const double one = estimate_memory(p, big.duration_s).total_bytes;
    const double jobs = std::ceil(kMachineFraction * usable_memory_bytes() / one) + 1;
    if (jobs <= 64) {
      big.jobs = static_cast<int64_t>(jobs);
      big.repeat = big.jobs;
      EXPECT_NE(error_of([&] { plan_sweep(big); }).find("fewer --jobs"), std::string::npos);
      big.jobs = 1;
      big.repeat = 2;
      EXPECT_NO_THROW(plan_sweep(big));
    }
  }
  s.jobs = 1;
  s.sets = {"mu=0.5,0.5"};
  s.duration_s = 0.01;
  EXPECT_NO_THROW(plan_sweep(s));
  s.sets = {"mu=0.5", "contact.mu=0.2"};
  EXPECT_NE(error_of([&] { plan_sweep(s); }).find("set twice"), std::string::npos);
}

TEST(SweepRun, WritesOneRowPerRunAndResumes) {
  TempDir dir;
  const SweepSpec s = small_sweep(dir.path());
  SweepResult r = run_sweep(s);
  EXPECT_EQ(r.runs, 4u);
  EXPECT_EQ(r.done, 4u);
  EXPECT_EQ(r.skipped, 0u);
  EXPECT_EQ(r.failed, 0u) << (r.failures.empty() ? "" : r.failures[0]);
  auto csv = lines(slurp(r.csv_path));
  ASSERT_EQ(csv.size(), 5u);
  const auto header = split(csv[0], ',');
  for (const char* col : {"run", "hopper.outlet_d0", "contact.mu", "particles.seed", "status",
                          "flow_rate_per_s", "jammed", "avalanche_mean_grains", "alpha",
                          "density_contrast", "particles_left", "wall_time_s"})
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::vector<std::string> seeds, outlets;
  for (size_t i = 1; i < csv.size(); ++i) {
    auto f = split(csv[i], ',');
    ASSERT_EQ(f.size(), header.size()) << csv[i];
    EXPECT_EQ(f[column("status")], "done");
    EXPECT_EQ(f[column("particles_left")], "60");
    seeds.push_back(f[column("particles.seed")]);
    outlets.push_back(f[column("hopper.outlet_d0")]);
  }
  EXPECT_EQ(seeds, (std::vector<std::string>{"1", "2", "1", "2"}));
  EXPECT_EQ(outlets, (std::vector<std::string>{"4", "4", "5", "5"}));

  // rerun: every run is done, nothing is recomputed or rewritten
  const fs::path s1 = fs::path(s.out_dir) / "runs" / "p001-r00" / "summary.json";
  const std::string first = slurp(s1);
  const auto stamp = fs::last_write_time(s1);
  r = run_sweep(s);
  EXPECT_EQ(r.skipped, 4u);
  EXPECT_EQ(r.done, 0u);
  EXPECT_EQ(fs::last_write_time(s1), stamp);
  EXPECT_EQ(lines(slurp(r.csv_path)).size(), 5u);

  // an interrupted run (no summary) is redone, and comes out the same
  fs::remove(s1);
  r = run_sweep(s);
  EXPECT_EQ(r.skipped, 3u);
  EXPECT_EQ(r.done, 1u);
  const JsonValue a = parse_json(first), b = parse_json(slurp(s1));
  for (const char* key : {"steps", "kinetic_energy_erg", "particles_in_hopper"}) {
    ASSERT_NE(a.get(key), nullptr) << key;
    ASSERT_NE(b.get(key), nullptr) << key;
    EXPECT_EQ(a.get(key)->number, b.get(key)->number) << key;
  }

  // the same directory for a different sweep is refused
  SweepSpec other = s;
  other.sets = {"outlet_d0=4:6:1"};
  EXPECT_THROW(run_sweep(other), UsageError);
  // results of another run in a run's place are not overwritten
  std::string text = slurp(s1);
  text.replace(text.find("\"preset\": \""), 11, "\"preset\": \"x");
  std::ofstream(s1, std::ios::binary) << text;
  EXPECT_NE(error_of([&] { run_sweep(s); }).find("different run"), std::string::npos);
  SweepSpec forced = s;
  forced.force = true;
  r = run_sweep(forced);
  EXPECT_EQ(r.done, 4u);
}

TEST(SweepRun, EachRunIsTheSameAsItsCommandLine) {
  TempDir dir;
  const SweepSpec s = small_sweep(dir.path());
  ASSERT_EQ(run_sweep(s).failed, 0u);
  auto cmds = lines(slurp(fs::path(s.out_dir) / "commands.txt"));
  ASSERT_EQ(cmds.size(), 4u);
  // run the third point's command, as a cluster job would, elsewhere
  std::string cmd = cmds[3];
  const std::string run_dir = (fs::path(s.out_dir) / "runs" / "p001-r01").string();
  ASSERT_NE(cmd.find(run_dir), std::string::npos) << cmd;
  const fs::path alone = dir.path() / "alone";
  cmd.replace(cmd.find(run_dir), run_dir.size(), alone.string());
  Exec e = shell(cmd, dir.path());
  ASSERT_EQ(e.rc, 0) << cmd << "\n" << e.err;
  const JsonValue a = parse_json(slurp(fs::path(run_dir) / "summary.json"));
  const JsonValue b = parse_json(slurp(alone / "summary.json"));
  for (const char* key : {"steps", "kinetic_energy_erg", "particles_in_hopper",
                          "particles_through_outlet", "preset"}) {
    ASSERT_NE(a.get(key), nullptr) << key;
    EXPECT_EQ(a.get(key)->number, b.get(key)->number) << key;
    EXPECT_EQ(a.get(key)->text, b.get(key)->text) << key;
  }
  EXPECT_EQ(slurp(fs::path(run_dir) / "discharge.csv"), slurp(alone / "discharge.csv"));

  // a cluster's results are collected by the same sweep command
  fs::remove_all(run_dir);
  fs::create_directories(fs::path(run_dir).parent_path());
  fs::copy(alone, run_dir, fs::copy_options::recursive);
  SweepResult r = run_sweep(s);
  EXPECT_EQ(r.skipped, 4u);
}

TEST(SweepCommand, BadInputExitsTwoAndListPrintsTheRuns) {
  TempDir dir;
  const std::string exe = quote(HOPPER_EXE);
  Exec e = shell(exe + " sweep --set outlet_d0=4:12 --out " + quote((dir.path() / "s").string()),
                 dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("from:to:step"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(dir.path() / "s")) << "bad input left a directory behind";
  e = shell(exe + " sweep --set outlet_d0=4:6:1", dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("--out"), std::string::npos) << e.err;
  e = shell(exe + " sweep --set outlet_d0=4:6:1 --repeat 2 --list --out " +
                quote((dir.path() / "s").string()),
            dir.path());
  ASSERT_EQ(e.rc, 0) << e.err;
  auto l = lines(e.out);
  ASSERT_EQ(l.size(), 6u);
  EXPECT_NE(l[5].find("run --preset fig1 --set hopper.outlet_d0=6 --set particles.seed=2"),
            std::string::npos)
      << l[5];
  EXPECT_FALSE(fs::exists(dir.path() / "s")) << "--list wrote something";
}

TEST(SweepJson, ReadsTheSummariesAndRefusesMalformedText) {
  JsonValue v = parse_json(
      "{\"a\": {\"b\": [1, 2.5e3, -0.25], \"c\": \"x\\\"y\\n\\u00e9\"}, \"t\": true, \"n\": null}");
  ASSERT_NE(v.get("a.b"), nullptr);
  EXPECT_EQ(v.get("a.b")->items.size(), 3u);
  EXPECT_EQ(v.get("a.b")->items[1].number, 2500.0);
  EXPECT_EQ(v.get("a.c")->text, "x\"y\n\xc3\xa9");
  EXPECT_TRUE(v.get("t")->b);
  EXPECT_EQ(v.get("n")->type, JsonValue::Type::Null);
  EXPECT_EQ(v.get("a.z"), nullptr);
  EXPECT_EQ(v.find("c"), v.get("a.c"));
  for (const char* bad : {"", "{", "{\"a\" 1}", "[1,]", "{\"a\": 1} x", "tru", "\"open",
                          "{\"a\": 1e}"})
    EXPECT_THROW(parse_json(bad), std::runtime_error) << bad;
  EXPECT_THROW(parse_json(std::string(100, '[') + std::string(100, ']')), std::runtime_error);
}
