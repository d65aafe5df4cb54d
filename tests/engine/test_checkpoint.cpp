// Checkpoints: a run resumed from one is bit-identical to the run that was
// never interrupted (state hashes and whole checkpoints compared after more
// steps, live changes included), and a damaged file is refused with a
// message that says what is wrong.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/checkpoint.h"
#include "engine/simulation.h"

using namespace hopper;

namespace {

// a small hopper that starts to flow within a few thousand steps
Params small_hopper(Outflow outflow) {
  Params p;
  p.particles.count = 250;
  p.particles.fill_factor = 2.0;
  p.hopper.outlet_d0 = 6;
  p.run.outflow = outflow;
  p.particles.seed = 7;
  return p;
}

// the live changes of the test, applied at fixed steps of both runs
void live_changes(Simulation& s, int64_t step) {
  if (step == 3000) s.set("hopper.theta_deg", 40.0);
  if (step == 5000) s.set("contact.mu", 0.3);
  if (step == 7000) s.set_gate(true);
  if (step == 7600) s.set_gate(false);
  if (step == 8000) s.set("hopper.roughness", 0.2);
  if (step == 9000) s.set("hopper.outlet_d0", 5.0);
}

void run_to(Simulation& s, int64_t end) {
  while (s.steps() < end) {
    live_changes(s, s.steps());
    s.step();
  }
}

std::string expect_refused(const std::string& bytes, const std::string& piece) {
  try {
    restore_checkpoint(bytes, "test.ck");
  } catch (const CheckpointError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("test.ck"), std::string::npos) << m;
    EXPECT_NE(m.find(piece), std::string::npos) << "expected '" << piece << "' in: " << m;
    return m;
  }
  ADD_FAILURE() << "accepted a checkpoint that should be refused for: " << piece;
  return "";
}

// a record of a checkpoint, located for the tests that damage one
struct RecordAt {
  size_t data = 0;   // offset of the values
  uint64_t count = 0;
  uint8_t type = 0;
};

RecordAt find_record(const std::string& b, const std::string& name) {
  size_t at = kCheckpointHeaderBytes;
  const size_t end = b.size() - kCheckpointTrailerBytes;
  while (at < end) {
    uint16_t len;
    std::memcpy(&len, b.data() + at, 2);
    std::string n = b.substr(at + 2, len);
    RecordAt r;
    std::memcpy(&r.type, b.data() + at + 2 + len, 1);
    std::memcpy(&r.count, b.data() + at + 3 + len, 8);
    r.data = at + 11 + len;
    const size_t es = r.type == 1 || r.type == 4 || r.type == 6 ? 8 : r.type == 5 ? 1 : 4;
    if (n == name) return r;
    at = r.data + r.count * es;
  }
  ADD_FAILURE() << "no record " << name;
  return {};
}

void fix_checksum(std::string& b) {
  uint64_t h = fnv1a64(b.data(), b.size() - kCheckpointTrailerBytes);
  std::memcpy(b.data() + b.size() - kCheckpointTrailerBytes, &h, 8);
}

}  // namespace

class CheckpointResume : public ::testing::TestWithParam<Outflow> {};

TEST_P(CheckpointResume, IsBitIdenticalToTheUninterruptedRun) {
  const Params p = small_hopper(GetParam());
  const int64_t end = 16000;
  Simulation a(p);
  run_to(a, end);
  ASSERT_GT(a.passed(), 10) << "the test hopper should flow";
  if (GetParam() == Outflow::Recirculate) {
    ASSERT_GT(a.reinserted(), 10);
    EXPECT_EQ(a.removed(), 0);
  }

  // interrupt at several points: during a wall motion, while the gate is
  // closing, between changes
  for (int64_t at : {2000, 3001, 7300, 8003, 12000}) {
    SCOPED_TRACE("checkpoint at step " + std::to_string(at));
    Simulation b(p);
    run_to(b, at);
    const std::string bytes = checkpoint_bytes(b, "note " + std::to_string(at));
    RestoredRun r = restore_checkpoint(bytes, "mem");
    EXPECT_EQ(r.note, "note " + std::to_string(at));
    EXPECT_EQ(r.sim->steps(), at);
    EXPECT_EQ(r.sim->state_hash(), b.state_hash());
    run_to(*r.sim, end);
    EXPECT_EQ(r.sim->state_hash(), a.state_hash());
    EXPECT_EQ(r.sim->passed(), a.passed());
    EXPECT_EQ(r.sim->removed(), a.removed());
    EXPECT_EQ(r.sim->reinserted(), a.reinserted());
    EXPECT_EQ(r.sim->list_builds(), a.list_builds());
    // every saved field, not only the hashed ones, agrees
    EXPECT_EQ(checkpoint_bytes(*r.sim), checkpoint_bytes(a));
  }

  // resumed on another thread count, the run goes on alike (kept short: a
  // team of threads on a busy machine is slow, and the thread-count
  // independence of a step has its own test)
  Simulation b(p);
  run_to(b, 7300);
  const std::string bytes = checkpoint_bytes(b);
  RestoredRun two = restore_checkpoint(bytes, "mem", 2);
  EXPECT_EQ(two.sim->params().run.threads, 2);
  run_to(*two.sim, 7500);
  run_to(b, 7500);
  EXPECT_EQ(two.sim->state_hash(), b.state_hash());
}

INSTANTIATE_TEST_SUITE_P(Modes, CheckpointResume,
                         ::testing::Values(Outflow::Discharge, Outflow::Recirculate),
                         [](const ::testing::TestParamInfo<Outflow>& i) {
                           return std::string(to_string(i.param));
                         });

TEST(Checkpoint, RoundTripsBytesAndHandMadeScenes) {
  Params p;
  Scene scene;
  scene.gravity_y = -1000;
  for (int i = 0; i < 6; ++i) scene.grains.push_back({0.1 * i, 0.05 * (i % 2), 1.0, 0, 0.1});
  for (int k = 0; k < 10; ++k) scene.walls.push_back({-0.3 + 0.1 * k, -0.2, 0.1});
  Simulation s(p, scene);
  s.run(500);
  const std::string bytes = checkpoint_bytes(s, "scene");
  RestoredRun r = restore_checkpoint(bytes, "mem");
  EXPECT_EQ(checkpoint_bytes(*r.sim, "scene"), bytes);
  s.run(500);
  r.sim->run(500);
  EXPECT_EQ(r.sim->state_hash(), s.state_hash());
}

TEST(Checkpoint, DamagedFilesAreRefusedWithTheReason) {
  Simulation s(small_hopper(Outflow::Discharge));
  s.run(200);
  const std::string good = checkpoint_bytes(s);
  ASSERT_NO_THROW(restore_checkpoint(good, "test.ck"));

  // truncated anywhere
  for (size_t len : {size_t{0}, size_t{3}, size_t{8}, size_t{20}, size_t{39}, size_t{40},
                     good.size() / 2, good.size() - 9, good.size() - 1})
    expect_refused(good.substr(0, len), "truncated");
  // longer than the header says
  expect_refused(good + "x", "beyond the end");
  // not a checkpoint at all
  expect_refused("[particles]\ncount = 100\n" + std::string(64, ' '), "not a hopper checkpoint");
  // another format version
  {
    std::string b = good;
    uint32_t v = kCheckpointVersion + 1;
    std::memcpy(b.data() + 8, &v, 4);
    fix_checksum(b);
    expect_refused(b, "version " + std::to_string(v));
  }
  // the other byte order
  {
    std::string b = good;
    uint32_t bom = 0x04030201u;
    std::memcpy(b.data() + 12, &bom, 4);
    fix_checksum(b);
    expect_refused(b, "other byte order");
  }
  // one bit flipped in the records, or in the checksum itself
  for (size_t at : {size_t{40}, good.size() / 3, good.size() - 9, good.size() - 1}) {
    std::string b = good;
    b[at] = static_cast<char>(b[at] ^ 0x10);
    expect_refused(b, "checksum");
  }
}

TEST(Checkpoint, ContentThatBreaksInvariantsIsRefusedEvenWithAGoodChecksum) {
  Simulation s(small_hopper(Outflow::Discharge));
  s.run(3000);
  const std::string good = checkpoint_bytes(s);
  auto damaged = [&](const std::string& record, auto edit) {
    std::string b = good;
    RecordAt r = find_record(b, record);
    EXPECT_GT(r.count, 0u) << record;
    edit(b, r);
    fix_checksum(b);
    return b;
  };
  auto set_u32 = [](uint32_t v) {
    return [v](std::string& b, const RecordAt& r) { std::memcpy(b.data() + r.data, &v, 4); };
  };
  auto set_f64 = [](double v) {
    return [v](std::string& b, const RecordAt& r) { std::memcpy(b.data() + r.data, &v, 8); };
  };
  auto set_i64 = [](int64_t v) {
    return [v](std::string& b, const RecordAt& r) { std::memcpy(b.data() + r.data, &v, 8); };
  };
  expect_refused(damaged("list.col", set_u32(1u << 30)), "grain out of range");
  expect_refused(damaged("list.wcol", set_u32(1u << 30)), "wall grain out of range");
  expect_refused(damaged("list.row", set_u32(1u << 30)), "row index is inconsistent");
  expect_refused(damaged("grains.x", set_f64(std::nan(""))), "not finite");
  expect_refused(damaged("grains.x", set_f64(1e300)), "far outside the neighbour grid");
  expect_refused(damaged("grains.d", set_f64(-0.1)), "not positive");
  expect_refused(damaged("grains.id", set_u32(100000)), "grain ids");
  expect_refused(damaged("sim.removed", set_i64(5)), "does not add up");
  expect_refused(damaged("list.grid_nx", set_i64(1ll << 40)), "neighbour grid");
  expect_refused(damaged("hopper.height_cm", set_f64(1e200)), "container");
  expect_refused(damaged("shape", set_f64(5.0)), "wall geometry");
  expect_refused(damaged("param.hopper.theta_deg", set_f64(500.0)), "hopper.theta_deg");
  expect_refused(damaged("param.particles.count", set_i64(0)), "particles.count");
  expect_refused(damaged("sim.need_rebuild",
                         [](std::string& b, const RecordAt& r) { b[r.data] = 7; }),
                 "expected 0 or 1");
  // a record's type or length changed
  expect_refused(damaged("grains.vx", [](std::string& b, const RecordAt& r) {
                   b[r.data - 9] = 2;  // f64 -> f32
                 }),
                 "");
  // a record renamed: one unknown, one missing
  expect_refused(damaged("sim.steps", [](std::string& b, const RecordAt& r) {
                   b[r.data - 10] = 'X';  // the last letter of the name
                 }),
                 "sim.steps");
}

TEST(Checkpoint, FilesThatAreNotRegularOrTooLargeAreRefused) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("hopper-ck-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  EXPECT_THROW(load_checkpoint_file((dir / "missing.ck").string()), CheckpointError);
  EXPECT_THROW(load_checkpoint_file(dir.string()), CheckpointError);
  Simulation s(small_hopper(Outflow::Discharge));
  const std::string bytes = checkpoint_bytes(s);
  const fs::path f = dir / "run.ck";
  std::ofstream(f, std::ios::binary) << bytes;
  RestoredRun r = load_checkpoint_file(f.string());
  EXPECT_EQ(r.sim->state_hash(), s.state_hash());
  try {
    load_checkpoint_file(f.string(), 0, bytes.size() - 1);
    ADD_FAILURE() << "a file above the size limit was read";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("at most"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
