// Output files: atomic writes, no silent overwrite, unwritable directories
// refused before any simulation time is spent.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/command.h"
#include "app/files.h"
#include "tests/test_util.h"

namespace fs = std::filesystem;
using namespace hopper;
using hopper::test::slurp;
using hopper::test::quote;

namespace {

struct Exec {
  int rc = -1;
  std::string err;
  double seconds = 0;
};

Exec hopper_exe(const std::vector<std::string>& args, const fs::path& scratch) {
  std::string cmd = quote(HOPPER_EXE);
  for (const auto& a : args) cmd += " " + quote(a);
  const fs::path err = scratch / "stderr.txt";
  cmd += " >/dev/null 2>" + quote(err.string());
  auto t0 = std::chrono::steady_clock::now();
  int status = std::system(cmd.c_str());
  Exec e;
  e.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.err = slurp(err);
  return e;
}

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "hopper-files-XXXXXX").string();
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

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(AtomicWrite, ReplacesWholeAndLeavesNoTemporaries) {
  TempDir dir;
  const fs::path f = dir.path() / "out.csv";
  write_file_atomic(f.string(), "first\n");
  EXPECT_EQ(slurp(f), "first\n");
  write_file_atomic(f.string(), std::string(1 << 20, 'x'));
  EXPECT_EQ(slurp(f), std::string(1 << 20, 'x'));
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"out.csv"});
}

TEST(AtomicWrite, ConcurrentWritersNeverInterleave) {
  TempDir dir;
  const fs::path f = dir.path() / "shared.txt";
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 20; ++k)
        write_file_atomic(f.string(), std::string(100000, static_cast<char>('a' + t)));
    });
  }
  for (auto& t : threads) t.join();
  const std::string s = slurp(f);
  ASSERT_EQ(s.size(), 100000u);
  EXPECT_EQ(s, std::string(100000, s[0])) << "the file mixes two writers";
  EXPECT_EQ(entries(dir.path()), std::vector<std::string>{"shared.txt"});
}

TEST(AtomicWrite, FailureNamesThePathAndKeepsTheOldFile) {
  TempDir dir;
  const fs::path f = dir.path() / "keep.txt";
  write_file_atomic(f.string(), "old");
  const fs::path bad = dir.path() / "keep.txt" / "child.txt";  // parent is a file
  try {
    write_file_atomic(bad.string(), "new");
    FAIL() << "wrote below a regular file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(f), "old");
}

TEST(OutputDir, RefusesResultsAndCheckpointsUnlessForced) {
  TempDir dir;
  const fs::path out = dir.path() / "run";
  prepare_output_dir(out.string(), "summary.json", false);
  EXPECT_TRUE(fs::is_directory(out));
  EXPECT_TRUE(entries(out).empty()) << "the write probe was left behind";
  std::ofstream(out / "summary.json") << "{}";
  EXPECT_THROW(prepare_output_dir(out.string(), "summary.json", false), UsageError);
  EXPECT_NO_THROW(prepare_output_dir(out.string(), "summary.json", true));

  const fs::path unfinished = dir.path() / "unfinished";
  fs::create_directories(unfinished);
  std::ofstream(unfinished / kCheckpointFileName) << "ck";
  try {
    prepare_output_dir(unfinished.string(), "summary.json", false);
    FAIL() << "a directory holding a checkpoint was taken over";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
  }
  // a run resuming into its own directory leaves the checkpoint out of the list
  EXPECT_NO_THROW(prepare_output_dir(unfinished.string(), std::vector<std::string>{"summary.json"},
                                     false));

  std::ofstream(dir.path() / "afile") << "x";
  EXPECT_THROW(prepare_output_dir((dir.path() / "afile").string(), "", false), UsageError);
  EXPECT_THROW(prepare_output_dir((dir.path() / "afile" / "sub").string(), "", false),
               UsageError);
  EXPECT_THROW(prepare_output_dir("/proc/hopper-cannot-be-here", "", false), UsageError);
}

TEST(OutputFile, RefusesExistingFilesDirectoriesAndMissingParents) {
  TempDir dir;
  const fs::path f = dir.path() / "movie.mp4";
  EXPECT_NO_THROW(check_output_file(f.string(), false));
  std::ofstream(f) << "x";
  EXPECT_THROW(check_output_file(f.string(), false), UsageError);
  EXPECT_NO_THROW(check_output_file(f.string(), true));
  EXPECT_THROW(check_output_file(dir.path().string(), true), UsageError);
  EXPECT_THROW(check_output_file((dir.path() / "nope" / "a.mp4").string(), false), UsageError);
  EXPECT_EQ(slurp(f), "x");
}

TEST(RunOutputs, AreNotOverwrittenWithoutForce) {
  TempDir dir;
  const fs::path out = dir.path() / "fig1";
  Exec e = hopper_exe({"run", "--preset", "fig1", "--duration", "0.001", "-q", "--out",
                       out.string()},
                      dir.path());
  ASSERT_EQ(e.rc, 0) << e.err;
  const std::string summary = slurp(out / "summary.json");
  const std::string csv = slurp(out / "discharge.csv");
  ASSERT_FALSE(summary.empty());
  const auto listing = entries(out);

  e = hopper_exe({"run", "--preset", "fig2", "--duration", "0.001", "-q", "--out", out.string()},
                 dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("already holds results"), std::string::npos) << e.err;
  EXPECT_NE(e.err.find("--force"), std::string::npos) << e.err;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(slurp(out / "discharge.csv"), csv);
  EXPECT_EQ(entries(out), listing);

  e = hopper_exe({"run", "--preset", "fig2", "--duration", "0.001", "-q", "--force", "--out",
                  out.string()},
                 dir.path());
  EXPECT_EQ(e.rc, 0) << e.err;
  EXPECT_NE(slurp(out / "summary.json").find("\"preset\": \"fig2\""), std::string::npos);
}

TEST(RunOutputs, UnwritableDirectoryIsRefusedBeforeSimulating) {
  TempDir dir;
  // a 5 s run would take minutes: a quick exit shows that nothing was simulated
  Exec e = hopper_exe({"run", "--preset", "fig1", "--duration", "5", "-q", "--out",
                       "/proc/hopper-no-such-dir/out"},
                      dir.path());
  EXPECT_EQ(e.rc, 2) << e.err;
  EXPECT_NE(e.err.find("/proc/hopper-no-such-dir/out"), std::string::npos) << e.err;
  EXPECT_LT(e.seconds, 20.0);
  std::ofstream(dir.path() / "plainfile") << "x";
  e = hopper_exe({"run", "--preset", "fig1", "--duration", "5", "-q", "--out",
                  (dir.path() / "plainfile").string()},
                 dir.path());
  EXPECT_EQ(e.rc, 2);
  EXPECT_NE(e.err.find("not a directory"), std::string::npos) << e.err;
  EXPECT_EQ(slurp(dir.path() / "plainfile"), "x");
}
