// The preset reader, as a user meets it: every class of bad input gives exit
// code 2 and a message naming the place, the key and what is allowed; good
// input (bases, overrides, the built-in presets) reads back exactly.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/preset_io.h"
#include "engine/param_table.h"
#include "engine/simulation.h"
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

// runs the built hopper with `args`, capturing its output and exit code
Exec hopper_exe(const std::vector<std::string>& args, const fs::path& dir) {
  std::string cmd = quote(HOPPER_EXE);
  for (const auto& a : args) cmd += " " + quote(a);
  const fs::path out = dir / "stdout.txt", err = dir / "stderr.txt";
  cmd += " >" + quote(out.string()) + " 2>" + quote(err.string());
  int status = std::system(cmd.c_str());
  Exec e;
  e.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.out = slurp(out);
  e.err = slurp(err);
  return e;
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "hopper-presets-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }
  fs::path write(const std::string& name, const std::string& text) const {
    fs::path p = path_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

 private:
  fs::path path_;
};

// one class of bad input and the pieces its message must contain
struct BadCase {
  const char* name;
  const char* text;
  std::vector<std::string> expect;
};

const std::vector<BadCase>& bad_cases() {
  static const std::vector<BadCase> cases = {
      {"unknown_key", "[hopper]\nangle_deg = 30.0\n",
       {"bad.toml:2:1", "unknown key 'hopper.angle_deg'", "did you mean 'hopper.theta_deg'"}},
      {"misspelt_key", "[contact]\nmuu = 0.3\n",
       {"bad.toml:2:", "unknown key 'contact.muu'", "did you mean 'contact.mu'"}},
      {"unknown_table", "[hoper]\ntheta_deg = 30.0\n",
       {"bad.toml:1:", "unknown table [hoper]", "did you mean [hopper]"}},
      {"empty_unknown_table", "[particles]\ncount = 100\n[colours]\n",
       {"bad.toml:3:", "unknown table [colours]"}},
      {"key_outside_table", "count = 100\n",
       {"bad.toml:1:", "'count' must be inside its table", "[particles]"}},
      {"unknown_top_level", "colour = \"red\"\n",
       {"bad.toml:1:", "unknown key 'colour' at the top level", "did you mean"}},
      {"array_of_tables", "[[hopper]]\ntheta_deg = 30.0\n",
       {"bad.toml:1:", "'hopper' must be a table"}},
      {"nested_table", "[particles.extra]\nx = 1\n",
       {"bad.toml:", "unknown key 'particles.extra'", "tables do not nest"}},
      {"string_for_integer", "[particles]\ncount = \"many\"\n",
       {"bad.toml:2:", "particles.count = \"many\"", "must be an integer", "not a string",
        "integer in [1, 5000000]"}},
      {"float_for_integer", "[particles]\ncount = 1500.0\n",
       {"bad.toml:2:", "particles.count = 1500", "write 1500"}},
      {"bool_for_number", "[contact]\nmu = true\n",
       {"bad.toml:2:", "contact.mu = true", "must be a number, not a boolean", "[0, 10]"}},
      {"number_for_bool", "[contact]\nrotation = 1\n",
       {"bad.toml:2:", "contact.rotation = 1", "must be a boolean", "true or false"}},
      {"out_of_range", "[hopper]\ntheta_deg = 200.0\n",
       {"bad.toml:2:", "hopper.theta_deg = 200", "out of range", "[10, 180] deg"}},
      {"below_range", "[hopper]\nroughness = -0.1\n",
       {"bad.toml:2:", "hopper.roughness = -0.1", "out of range", "[0, 0.8]"}},
      {"negative_count", "[particles]\ncount = -5\n",
       {"bad.toml:2:", "particles.count = -5", "out of range"}},
      {"huge_count", "[particles]\ncount = 9223372036854775807\n",
       {"bad.toml:2:", "particles.count", "out of range", "integer in [1, 5000000]"}},
      {"not_a_number", "[contact]\nmu = nan\n",
       {"bad.toml:2:", "contact.mu", "not a finite number"}},
      {"infinite", "[run]\ndt_s = inf\n", {"bad.toml:2:", "run.dt_s", "not a finite number"}},
      {"bad_choice", "[run]\noutflow = \"recirc\"\n",
       {"bad.toml:2:", "run.outflow = recirc", "one of {discharge,recirculate}"}},
      {"syntax_error", "[hopper\ntheta_deg = 30.0\n", {"bad.toml:1:"}},
      {"duplicate_key", "[hopper]\ntheta_deg = 30.0\ntheta_deg = 40.0\n", {"bad.toml:3:"}},
      {"not_utf8", "[preset]\ntitle = \"\xff\xfe\"\n", {"bad.toml:2:"}},
      {"base_unknown", "base = \"no_such_preset\"\n",
       {"bad.toml:1:", "base preset 'no_such_preset'", "neither a built-in preset", "fig1"}},
      {"base_not_string", "base = 3\n", {"bad.toml:1:", "base = 3", "preset name or a path"}},
      {"base_empty", "base = \"\"\n", {"bad.toml:1:", "preset name or a path"}},
      {"base_in_table", "[preset]\nbase = \"fig1\"\n",
       {"bad.toml:2:", "base must be at the top of the file"}},
      {"cross_field", "[hopper]\nwidth_d0 = 10.0\noutlet_d0 = 9.0\n",
       {"bad.toml:3:", "hopper.outlet_d0 = 9", "do not fit the container width"}},
      {"error_in_base_names_base", "base = \"base_with_error.toml\"\n",
       {"base_with_error.toml:2:", "unknown key 'contact.muu'"}},
  };
  return cases;
}

}  // namespace

class PresetReaderBadInput : public ::testing::TestWithParam<size_t> {};

TEST_P(PresetReaderBadInput, ExitTwoWithPlaceKeyAndRange) {
  const BadCase& c = bad_cases()[GetParam()];
  TempDir dir;
  dir.write("base_with_error.toml", "[contact]\nmuu = 0.3\n");
  fs::path file = dir.write("bad.toml", c.text);
  Exec e = hopper_exe({"presets", "--show", file.string()}, dir.path());
  EXPECT_EQ(e.rc, 2) << c.name << ": " << e.err;
  EXPECT_TRUE(e.out.empty()) << c.name << ": printed a preset for bad input";
  for (const auto& piece : c.expect)
    EXPECT_NE(e.err.find(piece), std::string::npos)
        << c.name << ": message lacks '" << piece << "':\n" << e.err;
  // the same message in-process, as a ParamError
  try {
    load_preset(file.string());
    ADD_FAILURE() << c.name << ": accepted";
  } catch (const ParamError& err) {
    for (const auto& piece : c.expect)
      EXPECT_NE(std::string(err.what()).find(piece), std::string::npos)
          << c.name << ": " << err.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, PresetReaderBadInput,
                         ::testing::Range<size_t>(0, bad_cases().size()),
                         [](const ::testing::TestParamInfo<size_t>& i) {
                           return std::string(bad_cases()[i.param].name);
                         });

TEST(PresetReader, BaseCycleIsNamed) {
  TempDir dir;
  dir.write("a.toml", "base = \"b.toml\"\n");
  dir.write("b.toml", "base = \"a.toml\"\n");
  try {
    load_preset((dir.path() / "a.toml").string());
    FAIL() << "cycle accepted";
  } catch (const ParamError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("cycle"), std::string::npos) << m;
    EXPECT_NE(m.find("a.toml"), std::string::npos) << m;
    EXPECT_NE(m.find("b.toml"), std::string::npos) << m;
  }
}

TEST(PresetReader, BaseChainDeeperThanTheLimitIsRefused) {
  TempDir dir;
  const int n = kMaxBaseDepth + 2;
  for (int i = 0; i < n; ++i) {
    std::string text = i + 1 < n ? "base = \"p" + std::to_string(i + 1) + ".toml\"\n" : "";
    dir.write("p" + std::to_string(i) + ".toml", text);
  }
  try {
    load_preset((dir.path() / "p0.toml").string());
    FAIL() << "a chain of " << n << " bases accepted";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than"), std::string::npos) << e.what();
  }
  // a chain within the limit reads
  dir.write("q0.toml", "base = \"q1.toml\"\n[hopper]\ntheta_deg = 40.0\n");
  dir.write("q1.toml", "base = \"fig2\"\n[contact]\nmu = 0.25\n");
  Params p = load_preset((dir.path() / "q0.toml").string());
  EXPECT_EQ(p.hopper.theta_deg, 40.0);
  EXPECT_EQ(p.contact.mu, 0.25);
  EXPECT_EQ(p.hopper.outlet_d0, 10.0);   // from fig2
  EXPECT_EQ(p.contact.gamma_hz, 100.0);  // from fig2
}

TEST(PresetReader, BaseIsOverriddenAndResolvedNextToTheFile) {
  TempDir dir;
  fs::create_directories(dir.path() / "sub");
  dir.write("sub/parent.toml", "base = \"fig1\"\n[particles]\ncount = 700\n");
  dir.write("sub/child.toml", "base = \"parent.toml\"\n[hopper]\nroughness = 0.0\n");
  // read from elsewhere: the base path is relative to the child, not the cwd
  Params p = load_preset((dir.path() / "sub" / "child.toml").string());
  Params fig1 = load_preset("fig1");
  EXPECT_EQ(p.particles.count, 700);
  EXPECT_EQ(p.hopper.roughness, 0.0);
  EXPECT_EQ(p.hopper.theta_deg, fig1.hopper.theta_deg);
  EXPECT_EQ(p.contact.gamma_s_hz, fig1.contact.gamma_s_hz);
  EXPECT_EQ(p.info.title, fig1.info.title);
}

TEST(PresetReader, ABaseMayBeInvalidAloneWhenTheFileFixesIt) {
  TempDir dir;
  // 9 d0 of outlet does not fit 10 d0 of width; the child widens the container
  dir.write("narrow.toml", "[hopper]\nwidth_d0 = 10.0\noutlet_d0 = 9.0\n");
  dir.write("wide.toml", "base = \"narrow.toml\"\n[hopper]\nwidth_d0 = 40.0\n");
  EXPECT_THROW(load_preset((dir.path() / "narrow.toml").string()), ParamError);
  Params p = load_preset((dir.path() / "wide.toml").string());
  EXPECT_EQ(p.hopper.outlet_d0, 9.0);
  EXPECT_EQ(p.hopper.width_d0, 40.0);
}

TEST(PresetReader, FilesThatAreNotPresetsAreRefusedBeforeReading) {
  TempDir dir;
  fs::create_directories(dir.path() / "adir");
  EXPECT_THROW(load_preset((dir.path() / "adir").string()), ParamError);
  std::string big(kMaxPresetBytes + 10, '#');
  fs::path f = dir.write("big.toml", big);
  try {
    load_preset(f.string());
    FAIL() << "a file over the size limit was read";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("too large"), std::string::npos) << e.what();
  }
  Exec e = hopper_exe({"presets", "--show", "/dev/zero"}, dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("not a regular file"), std::string::npos) << e.err;
  e = hopper_exe({"presets", "--show", "no_such_preset_or_file"}, dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("neither a built-in preset"), std::string::npos) << e.err;
}

TEST(PresetReader, OverridesCheckKeyTypeAndRange) {
  Params p;
  apply_override(p, "outlet_d0=4.5");
  EXPECT_EQ(p.hopper.outlet_d0, 4.5);
  apply_override(p, "run.outflow=recirculate");
  EXPECT_EQ(p.run.outflow, Outflow::Recirculate);
  auto message = [&](const std::string& kv) {
    try {
      apply_override(p, kv);
    } catch (const ParamError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("outlet=4").find("did you mean 'hopper.outlet_d0'"), std::string::npos);
  EXPECT_NE(message("outlet_d0=wide").find("not a number"), std::string::npos);
  EXPECT_NE(message("theta_deg=5").find("[10, 180] deg"), std::string::npos);
  EXPECT_NE(message("contact.mu").find("expected key=value"), std::string::npos);
  EXPECT_NE(message("preset.title=\xff").find("UTF-8"), std::string::npos);

  TempDir dir;
  Exec e = hopper_exe({"run", "--preset", "fig1", "--set", "theta_deg=500", "--duration",
                       "0.001", "-q"},
                      dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("hopper.theta_deg = 500"), std::string::npos) << e.err;
}

TEST(PresetReader, ToTomlReadsBackBitForBit) {
  Params p = load_preset("fig2");
  p.contact.mu = 0.1 + 0.2;  // not the shortest decimal of anything simple
  p.hopper.theta_deg = 10.0 + std::ldexp(1.0, -40);
  p.particles.seed = 9007199254740991;
  p.info.title = "quote \" backslash \\ tab \t newline \n bell \x07 θ";
  p.run.outflow = Outflow::Recirculate;
  p.contact.rotation = true;
  Params q = parse_preset(to_toml(p), "roundtrip.toml", Params{});
  for (const FieldSpec& f : param_table()) {
    if (f.kind == FieldKind::Text) {
      EXPECT_EQ(field_to_string(p, f), field_to_string(q, f)) << f.key;
    } else {
      double a = field_value(p, f), b = field_value(q, f);
      EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << f.key << ": " << a << " vs " << b;
    }
  }
}

TEST(BuiltinPresets, EachHasATitleADescriptionAndRuns) {
  const auto names = preset_names();
  ASSERT_GE(names.size(), 13u);
  for (const char* expected : {"fig1", "fig2", "fig3", "fig4", "fig1_mu0", "fig1_smooth",
                               "fig1_mono", "fig3_smooth", "demo_clog", "demo_flat_silo",
                               "demo_steep_silo", "demo_rotation", "demo_mass_flow",
                               "demo_funnel_flow"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    Params p = load_preset(name);
    EXPECT_GT(p.info.title.size(), 10u);
    EXPECT_GT(p.info.description.size(), 100u);
    // not the parent's text: a preset that bases on another says what it is
    if (name != "fig1") {
      EXPECT_NE(p.info.title, load_preset("fig1").info.title);
    }
    Simulation sim(p);
    sim.run(20);
    EXPECT_EQ(sim.in_hopper() + sim.removed(), sim.total());
    EXPECT_EQ(sim.total(), p.particles.count);
  }
}

TEST(BuiltinPresets, ComparisonsDifferFromTheirFigureInOneThing) {
  auto differing = [](const Params& a, const Params& b) {
    std::vector<std::string> keys;
    for (const FieldSpec& f : param_table()) {
      if (std::string(f.key).rfind("preset.", 0) == 0) continue;
      if (field_to_string(a, f) != field_to_string(b, f)) keys.push_back(f.key);
    }
    return keys;
  };
  const Params fig1 = load_preset("fig1"), fig3 = load_preset("fig3");
  EXPECT_EQ(differing(fig1, load_preset("fig1_mu0")), std::vector<std::string>{"contact.mu"});
  EXPECT_EQ(differing(fig1, load_preset("fig1_smooth")),
            std::vector<std::string>{"hopper.roughness"});
  EXPECT_EQ(differing(fig1, load_preset("fig1_mono")),
            std::vector<std::string>{"particles.polydispersity"});
  EXPECT_EQ(differing(fig3, load_preset("fig3_smooth")),
            std::vector<std::string>{"hopper.roughness"});
  EXPECT_EQ(differing(fig1, fig3), std::vector<std::string>{"run.outflow"});
  EXPECT_EQ(load_preset("fig1_mu0").contact.mu, 0.0);
  EXPECT_EQ(load_preset("fig1_smooth").hopper.roughness, 0.0);
  EXPECT_EQ(load_preset("demo_flat_silo").hopper.theta_deg, 180.0);
  EXPECT_EQ(load_preset("demo_steep_silo").hopper.theta_deg, 10.0);
  EXPECT_TRUE(load_preset("demo_rotation").contact.rotation);
}

TEST(PresetsCommand, ListsEveryPresetWithItsTitle) {
  TempDir dir;
  Exec e = hopper_exe({"presets"}, dir.path());
  ASSERT_EQ(e.rc, 0) << e.err;
  for (const auto& name : preset_names()) {
    Params p = load_preset(name);
    EXPECT_NE(e.out.find(name + " "), std::string::npos) << name;
    EXPECT_NE(e.out.find(p.info.title), std::string::npos) << name;
  }
  // the paragraphs are wrapped, without trailing blanks
  std::istringstream lines(e.out);
  for (std::string line; std::getline(lines, line);) {
    EXPECT_TRUE(line.empty() || line.back() != ' ') << "'" << line << "'";
  }
}

TEST(PresetsReference, DocsFileMatchesTheTable) {
  const fs::path doc = fs::path(HOPPER_SOURCE_DIR) / "docs" / "presets.md";
  ASSERT_TRUE(fs::exists(doc)) << doc;
  EXPECT_EQ(slurp(doc), presets_reference_markdown())
      << "docs/presets.md is out of date: regenerate it with\n"
         "  hopper presets --reference > docs/presets.md";
  // and the reference names every key of the table
  const std::string md = presets_reference_markdown();
  for (const FieldSpec& f : param_table())
    EXPECT_NE(md.find("`" + std::string(f.key) + "`"), std::string::npos) << f.key;
}
