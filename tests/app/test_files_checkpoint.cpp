// Checkpoint files as `hopper run` writes and reads them: a resumed run ends
// in exactly the state of the uninterrupted one, and a damaged checkpoint is
// refused with exit code 2 before anything is written.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/files.h"
#include "engine/checkpoint.h"
#include "engine/simulation.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;
using hopper::test::quote;

namespace {

struct Exec {
  int rc = -1;
  std::string err;
};

class CheckpointRun : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "hopper-ckrun-XXXXXX").string();
    dir_ = ::mkdtemp(tmpl.data());
    std::ofstream(dir_ / "small.toml")
        << "base = \"fig3\"\n[particles]\ncount = 120\n[hopper]\noutlet_d0 = 5.0\n";
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Exec hopper(const std::vector<std::string>& args) {
    std::string cmd = quote(HOPPER_EXE);
    for (const auto& a : args) cmd += " " + quote(a);
    const fs::path err = dir_ / "stderr.txt";
    int status = std::system((cmd + " >/dev/null 2>" + quote(err.string())).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(err)};
  }
  std::string preset() const { return (dir_ / "small.toml").string(); }
  fs::path dir_;
};

}  // namespace

TEST_F(CheckpointRun, ResumedRunEndsInTheUninterruptedState) {
  // the interrupted run: checkpoints at 1/3 and 2/3 of its 0.02 s
  Exec e = hopper({"run", "--preset", preset(), "--duration", "0.02", "--checkpoint-every",
                   "0.01", "-q", "--out", (dir_ / "first").string()});
  ASSERT_EQ(e.rc, 0) << e.err;
  ASSERT_TRUE(fs::exists(dir_ / "first" / kCheckpointFileName));
  // the uninterrupted run, and the rest of the interrupted one
  e = hopper({"run", "--preset", preset(), "--duration", "0.04", "--checkpoint-every", "0.01",
              "-q", "--out", (dir_ / "whole").string()});
  ASSERT_EQ(e.rc, 0) << e.err;
  e = hopper({"run", "--resume", (dir_ / "first" / kCheckpointFileName).string(), "--duration",
              "0.04", "--checkpoint-every", "0.01", "--threads", "2", "-q", "--out",
              (dir_ / "rest").string()});
  ASSERT_EQ(e.rc, 0) << e.err;
  // the last checkpoints hold every field of the state: identical bytes
  const std::string whole = slurp(dir_ / "whole" / kCheckpointFileName);
  const std::string rest = slurp(dir_ / "rest" / kCheckpointFileName);
  ASSERT_GT(whole.size(), 1000u);
  RestoredRun a = restore_checkpoint(whole, "whole");
  RestoredRun b = restore_checkpoint(rest, "rest", 1);
  EXPECT_EQ(a.sim->steps(), b.sim->steps());
  EXPECT_EQ(a.sim->state_hash(), b.sim->state_hash());
  EXPECT_EQ(checkpoint_bytes(*a.sim, a.note), checkpoint_bytes(*b.sim, b.note));
  EXPECT_EQ(a.note, b.note);
  // and the summaries agree on the end state and say where the resumed part began
  const std::string sw = slurp(dir_ / "whole" / "summary.json");
  const std::string sr = slurp(dir_ / "rest" / "summary.json");
  auto field = [](const std::string& json, const std::string& key) {
    size_t at = json.find("\"" + key + "\": ");
    return at == std::string::npos ? std::string("?")
                                   : json.substr(at, json.find('\n', at) - at);
  };
  for (const char* key : {"steps", "kinetic_energy_erg", "particles_in_hopper",
                          "particles_through_outlet", "preset"})
    EXPECT_EQ(field(sw, key), field(sr, key)) << key;
  EXPECT_NE(sr.find("\"resumed_from_step\""), std::string::npos);
}

TEST_F(CheckpointRun, DamagedCheckpointsAreRefusedAndNothingIsWritten) {
  Exec e = hopper({"run", "--preset", preset(), "--duration", "0.004", "--checkpoint-every",
                   "0.002", "-q", "--out", (dir_ / "src").string()});
  ASSERT_EQ(e.rc, 0) << e.err;
  const std::string good = slurp(dir_ / "src" / kCheckpointFileName);
  ASSERT_GT(good.size(), 100u);
  struct Case {
    const char* name;
    std::string bytes;
    const char* expect;
  };
  std::string flipped = good;
  flipped[flipped.size() / 2] ^= 0x01;
  std::string version = good;
  version[8] = 9;
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.size() - 100), "truncated"},
      {"header only", good.substr(0, 20), "truncated"},
      {"empty", "", "truncated"},
      {"corrupt", flipped, "checksum"},
      {"version", version, "version 9"},
      {"not a checkpoint", "[particles]\ncount = 10\n", "not a hopper checkpoint"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path ck = dir_ / "bad.hck";
    std::ofstream(ck, std::ios::binary) << c.bytes;
    const fs::path out = dir_ / "out";
    e = hopper({"run", "--resume", ck.string(), "--duration", "0.01", "-q", "--out", out.string()});
    EXPECT_EQ(e.rc, 2) << e.err;
    EXPECT_NE(e.err.find(ck.string()), std::string::npos) << e.err;
    EXPECT_NE(e.err.find(c.expect), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(out)) << "a refused checkpoint created the output directory";
    EXPECT_EQ(slurp(ck), c.bytes) << "the checkpoint was changed";
  }
  EXPECT_EQ(slurp(dir_ / "src" / kCheckpointFileName), good);

  // misuse of the options
  const std::string ck = (dir_ / "src" / kCheckpointFileName).string();
  e = hopper({"run", "--resume", ck, "--set", "contact.mu=0", "--duration", "0.01", "-q"});
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("carries the run's parameters"), std::string::npos) << e.err;
  e = hopper({"run", "--resume", ck, "--duration", "0.001", "-q"});
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("longer --duration"), std::string::npos) << e.err;
  e = hopper({"run", "--preset", preset(), "--checkpoint-every", "0.001", "--duration", "0.002",
              "-q"});
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("needs --out"), std::string::npos) << e.err;
  e = hopper({"run", "--resume", (dir_ / "missing.hck").string(), "--duration", "0.01", "-q"});
  EXPECT_EQ(e.rc, 2);
}

TEST_F(CheckpointRun, AnUnfinishedRunIsResumedNotOverwritten) {
  const fs::path out = dir_ / "run";
  Exec e = hopper({"run", "--preset", preset(), "--duration", "0.004", "--checkpoint-every",
                   "0.002", "-q", "--out", out.string()});
  ASSERT_EQ(e.rc, 0) << e.err;
  // as if killed before the end: the checkpoint is there, the summary not
  fs::remove(out / "summary.json");
  const std::string ck = slurp(out / kCheckpointFileName);
  e = hopper({"run", "--preset", preset(), "--duration", "0.004", "-q", "--out", out.string()});
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("--resume"), std::string::npos) << e.err;
  EXPECT_EQ(slurp(out / kCheckpointFileName), ck);
  // resuming into its own directory replaces the checkpoint as it goes
  e = hopper({"run", "--resume", (out / kCheckpointFileName).string(), "--duration", "0.008",
              "--checkpoint-every", "0.002", "-q", "--out", out.string()});
  EXPECT_EQ(e.rc, 0) << e.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  RestoredRun r = restore_checkpoint(slurp(out / kCheckpointFileName), "after");
  EXPECT_GT(r.sim->steps(), 2000);
}
