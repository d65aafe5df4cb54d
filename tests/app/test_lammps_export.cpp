// export-lammps: the data file holds exactly hopper's initial state (ids,
// types, diameters, densities, positions, read back bit for bit), the deck
// carries the preset's coefficients and integrator, settings LAMMPS cannot
// run are refused with the reason, and the placement scales.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "app/command.h"
#include "app/lammps_export.h"
#include "app/preset_io.h"
#include "engine/simulation.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;

namespace {

class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/hopper-lammps-export-XXXXXX";
    path_ = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& s) const { return path_ / s; }

 private:
  fs::path path_;
};

struct DataAtom {
  int64_t id;
  int type;
  double d, rho, x, y, z;
};

double to_double(const std::string& t) {
  double v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  EXPECT_TRUE(r.ec == std::errc() && r.ptr == t.data() + t.size()) << t;
  return v;
}

// the Atoms section of a data file, and its header counts
std::vector<DataAtom> read_data(const fs::path& p, int64_t& natoms, int& ntypes) {
  std::ifstream in(p);
  std::string line;
  natoms = -1;
  ntypes = -1;
  bool atoms = false;
  std::vector<DataAtom> out;
  while (std::getline(in, line)) {
    if (line.find(" atoms") != std::string::npos && !atoms) natoms = std::stoll(line);
    if (line.find(" atom types") != std::string::npos) ntypes = std::stoi(line);
    if (line.rfind("Atoms", 0) == 0) {
      atoms = true;
      std::getline(in, line);  // blank
      continue;
    }
    if (!atoms || line.empty()) continue;
    std::istringstream s(line);
    std::string id, type, d, rho, x, y, z;
    s >> id >> type >> d >> rho >> x >> y >> z;
    out.push_back({std::stoll(id), std::stoi(type), to_double(d), to_double(rho), to_double(x),
                   to_double(y), to_double(z)});
  }
  return out;
}

Params preset(const std::string& name, const std::vector<std::string>& sets) {
  Params p = load_preset(name);
  for (const auto& s : sets) apply_override(p, s);
  return p;
}

LammpsExportOptions options(const fs::path& dir) {
  LammpsExportOptions o;
  o.out_dir = dir.string();
  o.preset_name = "test";
  return o;
}

}  // namespace

TEST(ExportLammps, DataFileIsHoppersInitialState) {
  TempDir d;
  Params p = preset("fig1", {"particles.count=300"});
  LammpsExportResult r = export_lammps(p, options(d / "x"));
  Simulation sim(p);
  const Grains& g = sim.grains();
  const WallGrains& w = sim.walls();

  int64_t natoms = 0;
  int ntypes = 0;
  auto atoms = read_data(r.data_path, natoms, ntypes);
  ASSERT_EQ(natoms, static_cast<int64_t>(g.size() + w.size()));
  ASSERT_EQ(atoms.size(), static_cast<size_t>(natoms));
  EXPECT_EQ(ntypes, 3);
  EXPECT_EQ(r.grains, 300);
  EXPECT_EQ(r.wall_grains, static_cast<int64_t>(w.size()));
  EXPECT_EQ(r.gate_grains, 0);

  std::unordered_map<int64_t, const DataAtom*> by_id;
  for (const auto& a : atoms) {
    EXPECT_TRUE(by_id.emplace(a.id, &a).second) << "id " << a.id << " twice";
    EXPECT_EQ(a.z, 0.0);
    EXPECT_EQ(a.rho, p.particles.density_g_cm3);
  }
  // flowing grain with hopper id k is LAMMPS id k + 1, type 1, bit for bit
  for (size_t i = 0; i < g.size(); ++i) {
    auto it = by_id.find(static_cast<int64_t>(g.id[i]) + 1);
    ASSERT_NE(it, by_id.end());
    const DataAtom& a = *it->second;
    EXPECT_EQ(a.type, 1);
    EXPECT_EQ(a.d, g.d[i]);
    EXPECT_EQ(a.x, g.x[i]);
    EXPECT_EQ(a.y, g.y[i]);
    // LAMMPS's mass for atom_style sphere, density*(4/3)*pi*r^3, is hopper's
    const double r_cm = 0.5 * a.d;
    EXPECT_NEAR(a.rho * 4.0 / 3.0 * M_PI * r_cm * r_cm * r_cm, g.m[i], 1e-15 * g.m[i]);
  }
  // wall grains follow, type 2, in the engine's order
  for (size_t k = 0; k < w.size(); ++k) {
    auto it = by_id.find(static_cast<int64_t>(g.size() + k) + 1);
    ASSERT_NE(it, by_id.end());
    EXPECT_EQ(it->second->type, 2);
    EXPECT_EQ(it->second->x, w.x[k]);
    EXPECT_EQ(it->second->y, w.y[k]);
    EXPECT_EQ(it->second->d, w.d[k]);
  }
  // every atom inside the box of the data file
  const std::string data = slurp(r.data_path);
  for (const auto& a : atoms) {
    EXPECT_GT(a.x, r.box_cm[0]);
    EXPECT_LT(a.x, r.box_cm[1]);
    EXPECT_GT(a.y, r.box_cm[2]);
    EXPECT_LT(a.y, r.box_cm[3]);
  }
  EXPECT_LT(r.box_cm[2], -p.run.remove_below_d0 * p.d0_cm()) << "the removal line is outside the box";
  // and the preset the deck runs, for the importer
  EXPECT_EQ(to_toml(load_preset(r.preset_path)), to_toml(p));
}

TEST(ExportLammps, DeckCarriesTheCoefficients) {
  TempDir d;
  Params p = preset("fig1", {"particles.count=200", "contact.Y_g_s2=2e6", "contact.k_s_g_s2=1234",
                             "contact.gamma_hz=321", "contact.gamma_s_hz=123", "contact.mu=0.7",
                             "run.dt_s=2e-6", "run.gravity_cm_s2=981", "measure.frame_steps=50"});
  LammpsExportOptions o = options(d / "x");
  o.duration_s = 0.01;
  LammpsExportResult r = export_lammps(p, o);
  const std::string deck = slurp(r.input_path);
  EXPECT_NE(deck.find("\npair_style      gran/hooke/history 2e+06 1234 321 123 0.7 1 limit_damping\n"),
            std::string::npos)
      << deck;
  EXPECT_NE(deck.find("\ntimestep        2e-06\n"), std::string::npos);
  EXPECT_NE(deck.find("\nfix             integrate flow nve\n"), std::string::npos);
  EXPECT_NE(deck.find("gravity 981 vector 0 -1 0\n"), std::string::npos);
  EXPECT_NE(deck.find("\nvariable run_steps    index 5000 "), std::string::npos);
  EXPECT_NE(deck.find("\nvariable dump_every   index 50 "), std::string::npos);
  EXPECT_NE(deck.find("\nfix             walls walls freeze\n"), std::string::npos);
  EXPECT_NE(deck.find("region          drain block INF INF INF -0.4 INF INF"), std::string::npos);
  EXPECT_NE(deck.find("id type x y vx vy radius"), std::string::npos);
  EXPECT_NE(deck.find("\nunits           cgs\n"), std::string::npos);
  EXPECT_NE(deck.find("\ndimension       2\n"), std::string::npos);
  EXPECT_NE(deck.find("\nfix             2d all enforce2d\n"), std::string::npos);
  EXPECT_EQ(deck.find("delete_atoms"), std::string::npos) << "no gate, nothing to delete";
  // each difference is in the deck's comment block
  for (const auto& diff : r.mapping.differences) {
    std::string first_words = diff.substr(0, 30);
    EXPECT_NE(deck.find(first_words), std::string::npos) << first_words;
  }
  // hopper's clamp F_n >= 0 is LAMMPS's limit_damping; without the clamp
  // the deck says what differs
  EXPECT_TRUE(r.mapping.limit_damping);
  EXPECT_EQ(deck.find("xmu*|F_n|"), std::string::npos);
  Params nc = preset("fig1", {"particles.count=200", "contact.clamp_normal=false"});
  LammpsExportResult rnc = export_lammps(nc, options(d / "noclamp"));
  const std::string deck_nc = slurp(rnc.input_path);
  EXPECT_NE(deck_nc.find("\npair_style      gran/hooke/history 1e+06 1000 500 250 0.5 1\n"),
            std::string::npos);
  EXPECT_NE(deck_nc.find("xmu*|F_n|"), std::string::npos);

  // rotation on: nve/sphere, and the inertia named
  Params q = preset("fig1", {"particles.count=200", "contact.rotation=true"});
  LammpsExportResult rq = export_lammps(q, options(d / "rot"));
  const std::string deck_rot = slurp(rq.input_path);
  EXPECT_NE(deck_rot.find("\nfix             integrate flow nve/sphere\n"), std::string::npos);
  EXPECT_NE(deck_rot.find("(2/5)*m*r^2"), std::string::npos);
}

TEST(ExportLammps, FrictionlessAndPureDynamicFriction) {
  TempDir d;
  // mu = 0: no tangential force in either code; Kt = gamma_t = 0 avoids 0/0
  Params p = preset("fig1", {"particles.count=100", "contact.mu=0"});
  LammpsMapping m = lammps_mapping(p);
  EXPECT_EQ(m.kt_g_s2, 0);
  EXPECT_EQ(m.gamma_t_hz, 0);
  EXPECT_EQ(m.dampflag, 0);
  LammpsExportResult r = export_lammps(p, options(d / "mu0"));
  EXPECT_NE(slurp(r.input_path).find("gran/hooke/history 1e+06 0 500 0 0 0 limit_damping\n"), std::string::npos);

  // gamma_s = 0: pure static friction (eq. 2b), no tangential damping
  Params s = preset("fig1", {"particles.count=100", "contact.gamma_s_hz=0"});
  LammpsExportResult rs = export_lammps(s, options(d / "gs0"));
  EXPECT_EQ(rs.mapping.dampflag, 0);
  EXPECT_NE(slurp(rs.input_path).find("gran/hooke/history 1e+06 1000 500 0 0.5 0 limit_damping\n"),
            std::string::npos);

  // k_s = 0 with friction: eq. 2c, which gran/hooke/history turns into NaN
  Params q = preset("fig1", {"particles.count=100", "contact.k_s_g_s2=0"});
  try {
    lammps_mapping(q);
    FAIL() << "k_s = 0 with mu > 0 was exported";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("contact.k_s_g_s2 = 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("allowed for export"), std::string::npos) << e.what();
  }
  EXPECT_THROW(export_lammps(q, options(d / "ks0")), ParamError);
  EXPECT_FALSE(fs::exists(d / "ks0" / kLammpsInputName));
}

TEST(ExportLammps, GateAndRecirculation) {
  TempDir d;
  Params p = preset("fig1", {"particles.count=200", "hopper.gate_closed=true"});
  LammpsExportOptions o = options(d / "gate");
  o.settle_s = 0.033;
  LammpsExportResult r = export_lammps(p, o);
  Simulation sim(p);
  int64_t gate = 0;
  for (uint32_t id : sim.walls().id) gate += (id >> 24) == HopperWalls::kGate;
  ASSERT_GT(gate, 0);
  EXPECT_EQ(r.gate_grains, gate);
  int64_t natoms = 0;
  int ntypes = 0;
  auto atoms = read_data(r.data_path, natoms, ntypes);
  EXPECT_EQ(std::count_if(atoms.begin(), atoms.end(), [](const DataAtom& a) { return a.type == 3; }),
            gate);
  EXPECT_EQ(r.settle_steps, 10000);
  const std::string deck = slurp(r.input_path);
  const size_t settle = deck.find("\"run ${settle_steps}\"");
  const size_t del = deck.find("\ndelete_atoms    group gate compress no\n");
  const size_t run = deck.find("\nrun             ${run_steps}");
  ASSERT_NE(settle, std::string::npos);
  ASSERT_NE(del, std::string::npos);
  ASSERT_NE(run, std::string::npos);
  EXPECT_LT(settle, del);
  EXPECT_LT(del, run);

  // fig3 recirculates: the deck discharges and its preset.toml says so
  Params q = preset("fig3", {"particles.count=200"});
  ASSERT_EQ(q.run.outflow, Outflow::Recirculate);
  LammpsExportResult rq = export_lammps(q, options(d / "fig3"));
  EXPECT_TRUE(rq.mapping.discharge_instead_of_recirculate);
  EXPECT_EQ(load_preset(rq.preset_path).run.outflow, Outflow::Discharge);
  EXPECT_NE(slurp(rq.input_path).find("LAMMPS has no such re-insertion"), std::string::npos);
}

TEST(ExportLammps, RefusesToOverwriteAndBadOptions) {
  TempDir d;
  Params p = preset("fig1", {"particles.count=100"});
  export_lammps(p, options(d / "x"));
  EXPECT_THROW(export_lammps(p, options(d / "x")), UsageError);
  LammpsExportOptions o = options(d / "x");
  o.force = true;
  EXPECT_NO_THROW(export_lammps(p, o));
  o.duration_s = -1;
  EXPECT_THROW(export_lammps(p, o), ParamError);

  auto run = [&](const std::string& args) {
    std::string cmd = std::string(HOPPER_EXE) + " export-lammps " + args + " >" +
                      (d / "out.txt").string() + " 2>" + (d / "err.txt").string();
    int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  EXPECT_EQ(run("--preset fig1 --particles 100 --out " + (d / "cli").string()), 0);
  EXPECT_NE(slurp(d / "out.txt").find("mpirun -np"), std::string::npos);
  EXPECT_EQ(run("--preset fig1 --particles 100 --out " + (d / "cli").string()), 2);
  EXPECT_EQ(run("--preset fig1 --particles -5 --out " + (d / "cli2").string()), 2);
  EXPECT_EQ(run("--preset fig1 --particles 100000000 --out " + (d / "cli3").string()), 2);
  EXPECT_NE(slurp(d / "err.txt").find("particles.count"), std::string::npos) << slurp(d / "err.txt");
  EXPECT_EQ(run("--preset fig1 --set contact.k_s_g_s2=0 --out " + (d / "cli4").string()), 2);
}

TEST(ExportLammps, PlacementScalesWithoutOverlap) {
  // a large fill: no two grains (nor a grain and a wall grain) overlap in
  // the data file, checked on a cell grid
  TempDir d;
  Params p = preset("fig1", {"particles.count=50000"});
  const auto t0 = std::chrono::steady_clock::now();
  LammpsExportResult r = export_lammps(p, options(d / "big"));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int64_t natoms = 0;
  int ntypes = 0;
  auto atoms = read_data(r.data_path, natoms, ntypes);
  ASSERT_EQ(r.grains, 50000);
  double d_max = 0;
  for (const auto& a : atoms) d_max = std::max(d_max, a.d);
  const double cell = d_max;
  const double x0 = r.box_cm[0], y0 = r.box_cm[2];
  const int nx = static_cast<int>((r.box_cm[1] - x0) / cell) + 1;
  const int ny = static_cast<int>((r.box_cm[3] - y0) / cell) + 1;
  std::vector<std::vector<uint32_t>> grid(static_cast<size_t>(nx) * ny);
  for (uint32_t i = 0; i < atoms.size(); ++i) {
    int cx = static_cast<int>((atoms[i].x - x0) / cell), cy = static_cast<int>((atoms[i].y - y0) / cell);
    grid[static_cast<size_t>(cy) * nx + cx].push_back(i);
  }
  int64_t overlaps = 0;
  for (uint32_t i = 0; i < atoms.size(); ++i) {
    if (atoms[i].type != 1) continue;
    int cx = static_cast<int>((atoms[i].x - x0) / cell), cy = static_cast<int>((atoms[i].y - y0) / cell);
    for (int yy = std::max(0, cy - 1); yy <= std::min(ny - 1, cy + 1); ++yy)
      for (int xx = std::max(0, cx - 1); xx <= std::min(nx - 1, cx + 1); ++xx)
        for (uint32_t j : grid[static_cast<size_t>(yy) * nx + xx]) {
          if (j == i) continue;
          double dx = atoms[i].x - atoms[j].x, dy = atoms[i].y - atoms[j].y;
          double c = 0.5 * (atoms[i].d + atoms[j].d);
          if (dx * dx + dy * dy < c * c) ++overlaps;
        }
  }
  EXPECT_EQ(overlaps, 0);
  // generous: the placement is O(N), a fraction of a second here
  EXPECT_LT(wall, 20.0);
}
