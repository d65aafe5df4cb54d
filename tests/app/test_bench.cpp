// hopper bench as a user runs it: a row per particle count and thread
// count, the thread counts in turns, each against the first; bad options
// refused before any work.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/test_util.h"

namespace fs = std::filesystem;
using hopper::test::quote;
using hopper::test::slurp;

namespace {

struct Exec {
  int rc = -1;
  std::string out, err;
};

Exec bench(const std::string& args) {
  std::string tmpl = (fs::temp_directory_path() / "hopper-bench-XXXXXX").string();
  const fs::path dir = ::mkdtemp(tmpl.data());
  const std::string cmd = quote(HOPPER_EXE) + " bench " + args + " >" +
                          quote((dir / "out.txt").string()) + " 2>" +
                          quote((dir / "err.txt").string());
  const int status = std::system(cmd.c_str());
  Exec e;
  e.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.out = slurp(dir / "out.txt");
  e.err = slurp(dir / "err.txt");
  fs::remove_all(dir);
  return e;
}

struct Row {
  long long particles = 0, threads = 0, steps = 0;
  double median = 0, vs_first = 0;
  std::string machine;   // a number, or - where not measured
};

// the table's rows: the lines of `out` that read as `read` takes them
template <class T, class Read>
std::vector<T> table(const std::string& out, Read read) {
  std::vector<T> r;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    T row;
    if (read(f, row)) r.push_back(row);
  }
  return r;
}

std::vector<Row> rows(const std::string& out) {
  return table<Row>(out, [](std::istringstream& f, Row& row) {
    std::string range;
    double steps_s = 0, grains = 0;
    return static_cast<bool>(f >> row.particles >> row.threads >> row.steps >> row.median >>
                             range >> steps_s >> grains >> row.vs_first >> row.machine);
  });
}

TEST(Bench, PrintsEveryThreadCountAgainstTheFirst) {
  const Exec e = bench("--particles 200 --threads 1 2 --repeats 2 --steps 200");
  ASSERT_EQ(e.rc, 0) << e.err;
  EXPECT_NE(e.out.find("vs first"), std::string::npos) << e.out;
  const std::vector<Row> r = rows(e.out);
  ASSERT_EQ(r.size(), 2u) << e.out;
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(r[k].particles, 200);
    EXPECT_EQ(r[k].threads, static_cast<long long>(k + 1));
    EXPECT_EQ(r[k].steps, 200);
    EXPECT_GT(r[k].median, 0.0);
  }
  EXPECT_DOUBLE_EQ(r[0].vs_first, 1.0);   // each round's run against itself
  EXPECT_GT(r[1].vs_first, 0.0);
  // the machine's capacity: one thread against itself; two one-thread runs
  // at once, measured where the machine has two cores
  EXPECT_EQ(r[0].machine, "1.00");
  if (std::thread::hardware_concurrency() >= 2) {
    // a measured ratio (its size is the machine's: under a loaded machine
    // the run alone can be slowed more than the two at once, so no bound
    // above is asserted here)
    const double c = std::stod(r[1].machine);
    EXPECT_TRUE(std::isfinite(c)) << e.out;
    EXPECT_GT(c, 0.0) << e.out;
  } else {
    EXPECT_EQ(r[1].machine, "-") << e.out;
  }
}

TEST(Bench, MachineCapacityIsNotMeasuredBeyondTheCores) {
  // more threads than cores: as many one-thread runs would only share them
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const Exec e = bench("--particles 100 --threads " + std::to_string(cores + 1) +
                       " --repeats 1 --steps 100");
  ASSERT_EQ(e.rc, 0) << e.err;
  const std::vector<Row> r = rows(e.out);
  ASSERT_EQ(r.size(), 1u) << e.out;
  EXPECT_EQ(r[0].machine, "-") << e.out;
  EXPECT_NE(e.out.find("'machine'"), std::string::npos) << e.out;   // the column explained
}

// --curve: a row per size and thread count; the first size's cost 1.00,
// the time a grain-step takes the inverse of the speed, the memory a grain
struct CurveRow {
  long long particles = 0, threads = 0, steps = 0;
  double median = 0, ns = 0, cost = 0;
  std::string bytes, peak;
};

std::vector<CurveRow> curve_rows(const std::string& out) {
  return table<CurveRow>(out, [](std::istringstream& f, CurveRow& row) {
    std::string range;
    return static_cast<bool>(f >> row.particles >> row.threads >> row.steps >> row.median >>
                             range >> row.ns >> row.cost >> row.bytes >> row.peak);
  });
}

TEST(Bench, CurvePrintsSpeedCostAndMemoryAgainstTheFirstSize) {
  const Exec e = bench("--curve --particles 300 1200 --threads 1 2 --repeats 2 --steps 200");
  ASSERT_EQ(e.rc, 0) << e.err;
  EXPECT_NE(e.out.find("cost vs first"), std::string::npos) << e.out;
  const std::vector<CurveRow> r = curve_rows(e.out);
  ASSERT_EQ(r.size(), 4u) << e.out;
  const long long sizes[] = {300, 1200, 300, 1200}, threads[] = {1, 1, 2, 2};
  for (size_t k = 0; k < r.size(); ++k) {
    EXPECT_EQ(r[k].particles, sizes[k]) << e.out;
    EXPECT_EQ(r[k].threads, threads[k]) << e.out;
    EXPECT_EQ(r[k].steps, 200);
    ASSERT_GT(r[k].median, 0.0) << e.out;
    // nanoseconds a grain-step: the median speed's inverse (printed to 3 digits)
    EXPECT_NEAR(r[k].ns, 1e9 / r[k].median, 0.01 * r[k].ns) << e.out;
    EXPECT_GT(r[k].cost, 0.0) << e.out;
    // the resident memory a grain: Linux tells it; the peak is at least
    // what is left after the run
    ASSERT_NE(r[k].bytes, "-") << e.out;
    const double bytes = std::stod(r[k].bytes);
    EXPECT_GT(bytes, 0.0) << e.out;
    if (r[k].peak != "-") {
      EXPECT_GE(std::stod(r[k].peak), bytes) << e.out;
    }
  }
  EXPECT_DOUBLE_EQ(r[0].cost, 1.0);   // each size against the same thread count's first
  EXPECT_DOUBLE_EQ(r[2].cost, 1.0);
}

// --phases: a row per size and thread count after the speeds, the shares
// of the timed wall time in percent
struct PhaseRow {
  long long particles = 0, threads = 0, builds = 0;
  double team = 0, alone = 0, build = 0, build_step = 0, outflow = 0, single = 0, rest = 0;
  std::string per_build, steps_per_build;
  std::vector<double> busy;   // each team thread's, percent (empty: -)
};

std::vector<PhaseRow> phase_rows(const std::string& out) {
  const size_t from = out.find("where the time went");
  if (from == std::string::npos) return {};
  return table<PhaseRow>(out.substr(from), [](std::istringstream& f, PhaseRow& row) {
    std::string v[7];
    if (!(f >> row.particles >> row.threads)) return false;
    for (std::string& x : v)
      if (!(f >> x) || x.empty() || x.back() != '%') return false;
    double* shares[] = {&row.team,    &row.alone,  &row.build, &row.build_step,
                        &row.outflow, &row.single, &row.rest};
    for (size_t k = 0; k < 7; ++k) *shares[k] = std::stod(v[k].substr(0, v[k].size() - 1));
    if (!(f >> row.builds >> row.per_build >> row.steps_per_build)) return false;
    for (std::string x; f >> x;)
      if (x != "-") row.busy.push_back(std::stod(x.substr(0, x.size() - 1)));
    return true;
  });
}

TEST(Bench, PhasesSplitTheTimedWallTime) {
  for (const char* mode : {"", "--curve "}) {
    SCOPED_TRACE(mode);
    const Exec e = bench(std::string(mode) +
                         "--particles 400 --threads 1 2 --repeats 1 --steps 600 --phases");
    ASSERT_EQ(e.rc, 0) << e.err;
    const std::vector<PhaseRow> r = phase_rows(e.out);
    ASSERT_EQ(r.size(), 2u) << e.out;
    for (size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(r[k].particles, 400) << e.out;
      EXPECT_EQ(r[k].threads, static_cast<long long>(k + 1)) << e.out;
      const double sum = r[k].team + r[k].alone + r[k].build + r[k].build_step + r[k].outflow +
                         r[k].single + r[k].rest;
      EXPECT_NEAR(sum, 100.0, 0.5) << e.out;   // seven shares rounded to 0.1
      EXPECT_GE(r[k].rest, -0.1) << e.out;     // the parts within the runs' time
      EXPECT_GT(r[k].alone + r[k].team, 50.0) << e.out;   // most of it in the batches
    }
    // one thread: nothing on a team; two: the team's batches (the bench's
    // runs start with the probe, whose first turns on the team come before
    // it may give up on it; the curve's runs start after 100 steps), and
    // each of its threads' work shown against them
    EXPECT_EQ(r[0].team, 0.0) << e.out;
    EXPECT_TRUE(r[0].busy.empty()) << e.out;
    if (std::string(mode).empty()) {
      EXPECT_GT(r[1].team, 0.0) << e.out;
    }
    if (r[1].team == 0.0) {
      EXPECT_TRUE(r[1].busy.empty()) << e.out;
      continue;
    }
    // (a thread the host keeps waiting, as when other tests share the two
    // vCPUs, can be busy for a few thousandths of the team's batches, which
    // the table may round to 0.0%: one of the two has work to show)
    ASSERT_EQ(r[1].busy.size(), 2u) << e.out;
    for (double b : r[1].busy) {
      EXPECT_GE(b, 0.0) << e.out;
      EXPECT_LT(b, 150.0) << e.out;   // (an estimate from every eighth step)
    }
    EXPECT_GT(r[1].busy[0] + r[1].busy[1], 0.0) << e.out;
  }
  // without --phases, no such table
  const Exec plain = bench("--particles 400 --threads 1 --repeats 1 --steps 100");
  ASSERT_EQ(plain.rc, 0) << plain.err;
  EXPECT_EQ(plain.out.find("where the time went"), std::string::npos) << plain.out;
}

TEST(Bench, RefusesBadOptionsWithTheAllowedRange) {
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"--threads 0", "--threads 0: allowed 1..256"},
      {"--particles 5", "--particles 5: allowed 10..5000000"},
      {"--steps 150", "--steps 150: allowed a multiple of 100"},
      {"--repeats 0", "--repeats: allowed 1..100"},
      {"--set contact.mu=-1", "contact.mu"},
      {"--curve --particles 5", "--particles 5: allowed 10..5000000"},
      {"--curve --steps 50", "--steps 50: allowed a multiple of 100"},
      {"--curve --set particles.diameter_cm=0", "particles.diameter_cm"},
  };
  for (const auto& c : cases) {
    const Exec e = bench(c.args);
    EXPECT_EQ(e.rc, 2) << c.args;
    EXPECT_NE(e.err.find(c.says), std::string::npos) << c.args << ": " << e.err;
    EXPECT_TRUE(rows(e.out).empty()) << c.args;   // no work done
  }
}

}  // namespace
