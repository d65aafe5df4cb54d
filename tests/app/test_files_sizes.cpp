// Hostile sizes: grain counts, container and box counts and durations
// beyond the documented limits, or a memory estimate beyond the machine,
// are refused with exit code 2 before anything is allocated.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/memory_estimate.h"
#include "engine/params.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::quote;

namespace {

struct Exec {
  int rc = -1;
  std::string err;
  double seconds = 0;
};

Exec hopper_exe(const std::vector<std::string>& args) {
  const fs::path err = fs::temp_directory_path() / ("hopper-sizes-" + std::to_string(::getpid()));
  std::string cmd = quote(HOPPER_EXE);
  for (const auto& a : args) cmd += " " + quote(a);
  auto t0 = std::chrono::steady_clock::now();
  int status = std::system((cmd + " >/dev/null 2>" + quote(err.string())).c_str());
  Exec e;
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::ostringstream s;
  s << in.rdbuf();
  e.err = s.str();
  fs::remove(err);
  return e;
}

struct SizeCase {
  const char* name;
  std::vector<std::string> args;
  std::vector<std::string> expect;
};

}  // namespace

TEST(HostileSizes, AreRefusedQuicklyWithTheLimit) {
  const std::vector<SizeCase> cases = {
      {"too many grains",
       {"--set", "particles.count=6000000"},
       {"particles.count = 6000000", "integer in [1, 5000000]"}},
      {"huge container",
       {"--set", "hopper.width_d0=100000", "--set", "hopper.height_d0=1000000"},
       {"neighbour grid", "cells", "allowed: at most 134217728"}},
      {"too many density boxes",
       {"--set", "particles.count=5000000", "--set", "measure.box_d0=0.5"},
       {"measure.box_d0 = 0.5", "density boxes", "allowed: at most 67108864"}},
      {"too long", {"--duration", "1e9"}, {"--duration", "(0, 10000] s"}},
      {"frames beyond memory",
       {"--duration", "10000", "--set", "run.dt_s=1e-9"},
       {"the run needs about", "density frames", "allowed: at most"}},
  };
  for (const SizeCase& c : cases) {
    SCOPED_TRACE(c.name);
    std::vector<std::string> args = {"run", "--preset", "fig1", "-q"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    Exec e = hopper_exe(args);
    EXPECT_EQ(e.rc, 2) << e.err;
    for (const auto& piece : c.expect)
      EXPECT_NE(e.err.find(piece), std::string::npos) << "lacks '" << piece << "': " << e.err;
    // refused before a fill of millions of grains or gigabytes were made
    EXPECT_LT(e.seconds, 15.0);
  }
}

TEST(MemoryEstimate, GrowsWithTheRunAndIsCheckedAgainstALimit) {
  Params p;
  const MemoryEstimate small = estimate_memory(p);
  EXPECT_GT(small.total_bytes, 1500 * kBytesPerGrain);
  EXPECT_LT(small.total_bytes, 64.0 * 1024 * 1024) << small.describe();
  EXPECT_EQ(small.frames, 0);
  Params big = p;
  big.particles.count = 150000;
  const MemoryEstimate large = estimate_memory(big);
  EXPECT_NEAR(large.grains_bytes / small.grains_bytes, 100.0, 1e-9);
  EXPECT_GT(large.grid_cells, 50 * small.grid_cells);
  const MemoryEstimate longer = estimate_memory(p, 1.0);
  EXPECT_NEAR(longer.frames, std::ceil(1.0 / (100 * 3.3e-6)), 1);
  EXPECT_GT(longer.total_bytes, small.total_bytes);

  EXPECT_GT(usable_memory_bytes(), 64.0 * 1024 * 1024);
  EXPECT_NO_THROW(check_memory_fits(p, 0.2));
  try {
    check_memory_fits(big, 1.0, 100.0 * 1024 * 1024);
    FAIL() << "150000 grains fit in 100 MiB";
  } catch (const ParamError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("particles.count = 150000"), std::string::npos) << m;
    EXPECT_NE(m.find("MiB"), std::string::npos) << m;
    EXPECT_NE(m.find("allowed: at most 80 MiB"), std::string::npos) << m;
  }
  // the documented limits hold in validate()
  Params boxes = p;
  boxes.particles.count = 5000000;
  boxes.measure.box_d0 = 0.5;
  EXPECT_THROW(validate(boxes), ParamError);
  boxes.measure.box_d0 = 1.56;
  EXPECT_NO_THROW(validate(boxes));
}
