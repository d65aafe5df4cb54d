// The window under a virtual X display: `hopper` started on a preset with a
// script of timed commands, checked through what it leaves behind: its
// exit code, the screenshot it took (a real picture: its size, many
// colours, grains in the view), the report of the state it ended in (the
// scripted changes took effect), the movie frames, the saved settings.
//
// The script's window commands run at exact simulated steps (the engine
// waits for the window there), so these checks do not depend on how fast
// the machine draws; --frames only bounds a run that went wrong.
#include <gtest/gtest.h>

#include <poll.h>
#include <signal.h>
#include <stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 1280, kHeight = 800;

struct Result {
  int code;
  std::string out;
};

// The virtual X display the tests' windows open on: one Xvfb for the whole
// program, on a display number it picks free itself (-displayfd), stopped
// at the end. Started here rather than through xvfb-run, whose own clean-up
// of its authority file can fail and then replaces the exit code of the
// program it ran (5) with its own.
class VirtualDisplay {
 public:
  // starts Xvfb and sets DISPLAY; an empty string, or what went wrong
  std::string start() {
    log_ = (fs::temp_directory_path() / ("hopper-gui-xvfb-" + std::to_string(::getpid()) + ".log"))
               .string();
    int fds[2];
    if (::pipe(fds) != 0) return std::string("pipe: ") + std::strerror(errno);
    pid_ = ::fork();
    if (pid_ < 0) return std::string("fork: ") + std::strerror(errno);
    if (pid_ == 0) {
      ::close(fds[0]);
      const std::string fd = std::to_string(fds[1]);
      FILE* err = std::freopen(log_.c_str(), "w", stderr);
      (void)err;
      ::execl(HOPPER_XVFB, HOPPER_XVFB, "-displayfd", fd.c_str(), "-screen", "0", "1600x1000x24",
              "-nolisten", "tcp", static_cast<char*>(nullptr));
      std::_Exit(127);
    }
    ::close(fds[1]);
    // Xvfb writes the display number and a newline once it accepts clients
    std::string number;
    pollfd p{fds[0], POLLIN, 0};
    while (number.find('\n') == std::string::npos) {
      if (::poll(&p, 1, 60000) <= 0) break;
      char buf[16];
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n <= 0) break;
      number.append(buf, static_cast<size_t>(n));
    }
    ::close(fds[0]);
    if (number.empty() || number.find('\n') == std::string::npos) {
      std::stringstream s;
      s << std::ifstream(log_).rdbuf();   // (before stop() removes it)
      stop();
      return "Xvfb (" + std::string(HOPPER_XVFB) + ") gave no display number; its output: " + s.str();
    }
    number.erase(number.find('\n'));
    ::setenv("DISPLAY", (":" + number).c_str(), 1);
    return {};
  }

  void stop() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
      pid_ = -1;
      std::error_code ec;
      fs::remove(log_, ec);
    }
  }

 private:
  pid_t pid_ = -1;
  std::string log_;
};

VirtualDisplay g_display;
std::string g_display_error = "not started";

class Gui : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { g_display_error = g_display.start(); }
  static void TearDownTestSuite() { g_display.stop(); }

  void SetUp() override {
    ASSERT_EQ(g_display_error, "") << "the virtual display did not start";
    dir_ = fs::temp_directory_path() /
           ("hopper-gui-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::string write_script(const std::string& text) const {
    std::string p = path("script.txt");
    std::ofstream(p) << text;
    return p;
  }

  // hopper on the virtual display, with the given options; stdout and
  // stderr kept
  Result hopper(const std::string& args) const {
    const std::string log = path("hopper.log");
    std::string cmd = std::string("'") + HOPPER_EXE + "' --width " + std::to_string(kWidth) + " --height " +
                      std::to_string(kHeight) + " " + args + " >'" + log + "' 2>&1";
    int st = std::system(cmd.c_str());
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, s.str()};
  }

  static std::string read(const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
};

// the number after "key": in the part of a JSON text from `from` on (the
// report's keys are unique within one run's object)
double number_after(const std::string& json, const std::string& key, const std::string& from = "") {
  size_t at = from.empty() ? 0 : json.find("\"" + from + "\"");
  if (at == std::string::npos) return std::nan("");
  size_t k = json.find("\"" + key + "\": ", at);
  if (k == std::string::npos) return std::nan("");
  return std::strtod(json.c_str() + k + key.size() + 4, nullptr);
}

std::string text_after(const std::string& json, const std::string& key, const std::string& from = "") {
  size_t at = from.empty() ? 0 : json.find("\"" + from + "\"");
  if (at == std::string::npos) return "";
  size_t k = json.find("\"" + key + "\": ", at);
  if (k == std::string::npos) return "";
  size_t b = k + key.size() + 4;
  size_t e = json.find_first_of(",\n", b);
  return json.substr(b, e - b);
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  bool load(const std::string& p) {
    int n = 0;
    unsigned char* d = stbi_load(p.c_str(), &w, &h, &n, 3);
    if (!d) return false;
    rgb.assign(d, d + size_t(w) * h * 3);
    stbi_image_free(d);
    return true;
  }
  // distinct colours in a rectangle (fractions of the size)
  size_t colours(double x0, double y0, double x1, double y1) const {
    std::set<uint32_t> c;
    for (int y = int(y0 * h); y < int(y1 * h); ++y)
      for (int x = int(x0 * w); x < int(x1 * w); ++x) {
        const unsigned char* p = &rgb[(size_t(y) * w + x) * 3];
        c.insert(uint32_t(p[0]) << 16 | uint32_t(p[1]) << 8 | p[2]);
      }
    return c.size();
  }
};

}  // namespace

TEST_F(Gui, AScriptChangesTheHopperLiveAndTakesAScreenshot) {
  const std::string shot = path("shot.png"), report = path("report.json");
  const std::string script = write_script(
      "# the paper's Fig. 1, then a narrower hopper with less friction\n"
      "at 0 s view color speed\n"
      "at 300 steps set hopper.theta_deg 20\n"
      "set contact.mu 0.3\n"
      "at 600 steps screenshot " + shot + "\n"
      "quit\n");
  Result r = hopper("--preset fig1 --no-settings --frames 20000 --script '" + script +
                    "' --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.out;

  // the state it ended in: the scripted changes, at the step the script named
  const std::string json = read(report);
  ASSERT_FALSE(json.empty()) << r.out;
  EXPECT_EQ(number_after(json, "hopper.theta_deg", "run"), 20) << json;
  EXPECT_EQ(number_after(json, "contact.mu", "run"), 0.3) << json;
  EXPECT_EQ(number_after(json, "step", "run"), 600) << json;
  EXPECT_EQ(number_after(json, "commands_applied", "run"), 2 + 3) << json;  // 2 sets, 3 holds
  EXPECT_EQ(text_after(json, "color_by"), "\"speed\"") << json;
  EXPECT_EQ(number_after(json, "exit_code"), 0) << json;

  // the screenshot: the window's size, and a real picture
  Image img;
  ASSERT_TRUE(img.load(shot)) << r.out;
  EXPECT_EQ(img.w, kWidth);
  EXPECT_EQ(img.h, kHeight);
  // the whole window: text, plots, grains
  EXPECT_GT(img.colours(0, 0, 1, 1), 200u);
  // the middle of the view: grains coloured by speed, not an empty background
  EXPECT_GT(img.colours(0.4, 0.4, 0.6, 0.9), 30u);
}

TEST_F(Gui, FrameCommandsRunWhilePausedAndTheEngineWaitsForNone) {
  const std::string shot = path("paused.png"), report = path("report.json");
  const std::string script = write_script(
      "at 150 steps pause\n"
      "at 150 steps gate close\n"
      "at 100 frames screenshot " + shot + "\n"
      "after 5 frames quit\n");
  Result r = hopper("--preset fig1 --set particles.count=400 --no-settings --frames 5000 "
                    "--script '" + script + "' --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = read(report);
  // the quit at frame 105 ends the run with that frame
  EXPECT_EQ(number_after(json, "frames"), 106) << json;
  EXPECT_EQ(text_after(json, "paused", "run"), "true") << json;
  EXPECT_EQ(number_after(json, "step", "run"), 150) << json;
  EXPECT_EQ(text_after(json, "hopper.gate_closed", "run"), "true") << json;
  Image img;
  ASSERT_TRUE(img.load(shot)) << r.out;
  EXPECT_GT(img.colours(0, 0, 1, 1), 100u);
}

TEST_F(Gui, CompareModeRunsTwoHoppersInLockStepAndRecordsAMovie) {
  const std::string frames = path("movie"), report = path("report.json"), shot = path("cmp.png");
  const std::string script = write_script(
      "view compare contact.mu=0\n"
      "view movie_steps 200\n"
      "record " + frames + "\n"
      "at 1000 steps record stop\n"
      "screenshot " + shot + "\n"
      "quit\n");
  Result r = hopper("--preset fig1 --set particles.count=400 --no-settings --frames 20000 "
                    "--script '" + script + "' --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = read(report);
  // run B is run A with μ = 0, shown at the same step
  EXPECT_EQ(number_after(json, "contact.mu", "run"), 0.5) << json;
  EXPECT_EQ(number_after(json, "contact.mu", "run_b"), 0) << json;
  EXPECT_EQ(number_after(json, "step", "run"), 1000) << json;
  // B waits for A at every lock step: while A does the script's last
  // commands at 1000, B is at 1000 or at the next lock step
  const double b = number_after(json, "step", "run_b");
  EXPECT_TRUE(b == 1000 || b == 1200) << json;
  EXPECT_EQ(text_after(json, "compare_key"), "\"contact.mu\"") << json;
  // a movie frame every 200 steps, at the lock step's common steps 200 to
  // 1000 (the recording starts at step 0, which both runs have left)
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(frames))
    if (e.path().extension() == ".png") ++n;
  EXPECT_EQ(n, 5u) << r.out;
  Image first;
  ASSERT_TRUE(first.load((fs::path(frames) / "frame_000000.png").string()));
  EXPECT_EQ(first.w, kWidth);
  EXPECT_GT(first.colours(0, 0, 1, 1), 100u);
  Image cmp;
  ASSERT_TRUE(cmp.load(shot));
  EXPECT_GT(cmp.colours(0, 0, 1, 1), 200u);
}

TEST_F(Gui, SettingsAndLayoutAreSavedBetweenRuns) {
  const std::string config = path("config"), report = path("report.json");
  std::string script = write_script(
      "view font_scale 1.5\n"
      "view theme dark\n"
      "view color diameter\n"
      "at 10 frames quit\n");
  Result r = hopper("--preset fig1 --set particles.count=300 --config-dir '" + config +
                    "' --script '" + script + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string ini = read(config + "/gui.ini");
  EXPECT_NE(ini.find("font_scale = 1.5"), std::string::npos) << ini;
  EXPECT_NE(ini.find("dark = true"), std::string::npos) << ini;
  EXPECT_NE(ini.find("color_by = diameter"), std::string::npos) << ini;
  EXPECT_NE(ini.find("last_preset = fig1"), std::string::npos) << ini;
  const std::string layout = read(config + "/imgui.ini");
  EXPECT_NE(layout.find("[Window][Controls]"), std::string::npos) << layout;

  // the next start reads them (and the preset of the last session)
  script = write_script("at 5 frames quit\n");
  r = hopper("--config-dir '" + config + "' --set particles.count=300 --script '" + script +
             "' --report '" + report + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = read(report);
  EXPECT_EQ(number_after(json, "font_scale"), 1.5) << json;
  EXPECT_EQ(text_after(json, "dark"), "true") << json;
  EXPECT_EQ(text_after(json, "color_by"), "\"diameter\"") << json;
  EXPECT_EQ(text_after(json, "preset", "run"), "\"fig1\"") << json;
}

TEST_F(Gui, ARefusedScriptedChangeFailsTheRun) {
  // a live change the running hopper cannot take (an outlet wider than the
  // container) is an error found only at run time: reported, exit code 2
  const std::string script = write_script(
      "at 100 steps set hopper.outlet_d0 150\n"
      "at 200 steps quit\n");
  Result r = hopper("--preset fig1 --set particles.count=300 --no-settings --frames 20000 "
                    "--script '" + script + "'");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("hopper.outlet_d0"), std::string::npos) << r.out;
}
