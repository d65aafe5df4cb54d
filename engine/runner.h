// Runner: the simulation on its own thread, driven by commands, seen through
// snapshots.
//
// The UI thread posts Commands (a short mutex-guarded queue; posting never
// waits for a step) and takes the latest Snapshot (a lock-free triple
// buffer: the engine writes one slot, the reader holds another, the third is
// the newest finished one; latest wins, nothing queues up). The engine
// thread loops: apply the commands that are due, step a burst, publish. So
// the UI never waits for the engine and the engine never waits for a frame,
// with two deliberate exceptions the UI asks for: a hold point (a scripted
// screenshot must show exactly the step it names) and frame sync (a movie
// recorded from the window needs every frame, evenly spaced in simulated
// time), where the engine waits at a step until the UI releases it.
//
// Determinism: commands change the simulation only between two steps. A
// command posted with at_step is applied when the simulation's step counter
// reaches that value, exactly, whatever the thread count, the burst size or
// the machine's speed; so a scripted run (engine/command_script.h) is
// reproducible bit for bit. A command without at_step applies at the next
// step boundary, wherever the engine happens to be; the runner records the
// step at which each command took effect (journal()), and replaying the
// journal as a script reproduces the session.
//
// Scheduled commands run in the order they were posted, each when the step
// counter reaches its step: a reset sets the counter back to 0, and the
// scheduled commands after it count from the new start.
//
// Pacing follows MuJoCo's simulate: at a chosen ratio of simulated to wall
// time the engine steps up to where the wall clock says it should be and
// sleeps otherwise, re-anchoring when it falls behind by more than a quarter
// second (a slow machine runs as fast as it can instead of piling up debt).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/params.h"
#include "engine/snapshot.h"

namespace hopper {

class Measurements;
class Simulation;

struct Command {
  enum class Kind {
    Set,        // key = text: a live parameter (Simulation::set)
    Gate,       // flag: closed
    Pause,      // flag: paused
    Step,       // count steps, then pause again (while paused)
    Reset,      // a new Simulation from params (null: the current parameters)
    SetSpeed,   // speed
    ClearJam,   // break the arch that blocks the outlet
    Hold,       // wait at this step until release(); count = the caller's tag
    FrameSync,  // count > 0: hold at every multiple of count steps; 0: off
  };
  Kind kind = Kind::Pause;
  std::string key, text;
  bool flag = false;
  int64_t count = 0;
  Speed speed;
  // Reset: the parameters of the new hopper (null: the current ones, live
  // changes included), then these key = value changes on top
  std::shared_ptr<const Params> params;
  std::vector<std::pair<std::string, std::string>> overrides;
  // apply when the step counter reaches this value; -1 = at the next boundary
  int64_t at_step = -1;

  static Command set(std::string key, std::string text, int64_t at = -1);
  static Command set(std::string key, double value, int64_t at = -1);
  static Command gate(bool closed, int64_t at = -1);
  static Command pause(bool paused, int64_t at = -1);
  static Command step(int64_t n);
  static Command reset(std::shared_ptr<const Params> p = nullptr, int64_t at = -1);
  static Command set_speed(Speed s, int64_t at = -1);
  static Command clear_jam(int64_t at = -1);
  static Command hold(int64_t tag, int64_t at);
  static Command frame_sync(int64_t every_steps);
};

// one command as it took effect
struct JournalEntry {
  uint64_t epoch;   // resets before it
  int64_t step;     // the step counter when it was applied
  Command command;  // a reset carries the full parameters it used
  bool ok;          // false: refused (the error is in the snapshot)
};

struct RunnerOptions {
  double publish_interval_s = 1.0 / 120;   // wall time between snapshots while running
  bool start_paused = false;
  Speed speed;                             // as fast as possible by default
  bool contacts = true;                    // copy contacts (force chains) into snapshots
  bool journal = true;                     // keep the journal of applied commands
  bool measure = true;                     // feed the measurements (engine/measurements.h)
  // the figures computed on demand (spectrum, flow rate, contrast, stagnant
  // zones) are refreshed at most this often, wall time
  double figures_interval_s = 0.2;
  // columns of the space–time plot a snapshot carries (the newest)
  int space_time_columns = 1024;
};

// Fills what a snapshot carries beyond the engine's data (Snapshot::extra)
// on the engine thread at each publication: the window's scene builder reads
// the Simulation itself. Each of the three snapshot buffers keeps its own
// extra, so a feed fills in place and allocates once.
class RunnerFeed {
 public:
  virtual ~RunnerFeed() = default;
  // fills s.extra (creating it when null); `m` may be null (no measurements)
  virtual void fill(const Simulation& sim, const Measurements* m, Snapshot& s) = 0;
  // a new simulation after a reset
  virtual void on_reset(const Simulation&) {}
};

class Runner {
 public:
  // Builds the simulation on the calling thread (throws ParamError on bad
  // parameters) and publishes its first snapshot; the engine thread starts
  // with start(), so that scheduled commands can be posted before any step.
  explicit Runner(const Params& p, RunnerOptions o = {}, std::shared_ptr<RunnerFeed> feed = nullptr);
  ~Runner();
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  void start();
  // Stops the engine thread at the next step boundary and joins it; the
  // last snapshot stays readable. Safe to call twice.
  void stop();
  bool running() const { return thread_.joinable(); }

  // Queues a command (any thread); never waits for a step to finish.
  void post(Command c);
  void post(std::vector<Command> cs);

  // The newest published snapshot (one reader thread only: the UI). The
  // pointer stays valid, and its contents unchanged, until the next call.
  const Snapshot& latest();

  // Lets the engine go on from the hold point numbered `hold_serial`
  // (Snapshot::hold_serial) — no effect if it is not holding there.
  void release(uint64_t hold_serial);

  // figures readable from any thread at any time
  uint64_t published() const { return published_.load(std::memory_order_acquire); }
  int64_t steps_done() const { return steps_done_.load(std::memory_order_relaxed); }

  // commands applied so far, in order (a copy)
  std::vector<JournalEntry> journal() const;

  // blocks until a snapshot with serial > `after` has been published, or
  // `timeout_s` passed; for tests and batch tools, never for the UI
  bool wait_published(uint64_t after, double timeout_s) const;

 private:
  void loop();
  void apply(const Command& c);
  void rebuild(const Params& p);
  void publish();
  void fill(Snapshot& s);
  void fill_measures(SnapshotMeasures& m, bool figures, bool same_run);
  void clear_jam();
  bool take_due(std::unique_lock<std::mutex>& lock, std::vector<Command>& out);
  int64_t next_event_step() const;

  RunnerOptions opt_;
  std::shared_ptr<RunnerFeed> feed_;

  // engine-thread state
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<Measurements> meas_;
  double figures_wall_s_ = -1;     // when the on-demand figures were last computed
  int64_t figures_frames_ = -1;    // and the frame count they were computed at
  SnapshotMeasures figures_;       // the last on-demand figures
  double start_wall_s_ = 0;
  double publish_s_ = 0;           // wall time spent in publish()
  bool in_loop_ = false;           // fill() runs on the engine thread (not the constructor's)
  uint64_t epoch_ = 0;
  uint64_t applied_ = 0;
  bool paused_ = false;
  int64_t single_steps_ = 0;
  Speed speed_;
  int64_t sync_every_ = 0;         // frame sync: hold at every multiple of this step
  bool sync_hold_pending_ = false; // a frame hold due once the present hold is released
  int64_t hold_tag_ = -1;          // tag of the hold being waited at
  uint64_t hold_serial_ = 0;       // its number (0: not holding)
  uint64_t holds_ = 0;
  std::string error_;
  uint64_t error_serial_ = 0;
  // pacing and rates
  double anchor_wall_s_ = 0;
  int64_t anchor_step_ = 0;
  struct Sample { double wall_s; int64_t steps; double particle_steps; };
  std::deque<Sample> samples_;
  int64_t total_steps_ = 0;        // over every epoch
  double total_particle_steps_ = 0;
  double step_wall_s_ = 0;   // the last batch's wall time a step (0: none yet)
  double last_publish_wall_s_ = -1;
  bool dirty_ = true;              // something changed since the last publication

  // shared with posting threads
  mutable std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Command> asap_;       // at the next boundary
  std::deque<Command> scheduled_;  // in posting order, each at its step
  std::vector<JournalEntry> journal_;
  uint64_t released_ = 0;          // hold serial released by the UI
  bool stop_ = false;

  // triple buffer
  Snapshot buf_[3];
  static constexpr uint32_t kFresh = 4;
  std::atomic<uint32_t> middle_{1};
  uint32_t back_ = 0;              // engine thread
  uint32_t front_ = 2;             // reader thread
  std::atomic<uint64_t> published_{0};
  mutable std::mutex pub_mu_;      // only for wait_published
  mutable std::condition_variable pub_cv_;

  std::atomic<int64_t> steps_done_{0};
  std::thread thread_;
};

// The journal as a script (engine/command_script.h) that replays the session.
std::string journal_text(const std::vector<JournalEntry>& journal, const Params& initial);

}  // namespace hopper
