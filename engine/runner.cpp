#include "engine/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <ctime>

#ifdef __linux__
#include <pthread.h>
#endif

#include "engine/measurements.h"
#include "engine/param_table.h"
#include "engine/simulation.h"

namespace hopper {

namespace {

// a re-anchor of the pacing clock when the engine is this far behind it
constexpr double kMaxLagS = 0.25;
// the rates in the stats panel are averaged over this much wall time
constexpr double kRateWindowS = 0.5;
// the longest sleep of a paced engine before it looks at the queue again
constexpr double kMaxSleepS = 0.05;

// processor time of the calling thread
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------
// commands

Command Command::set(std::string key, std::string text, int64_t at) {
  Command c;
  c.kind = Kind::Set;
  c.key = std::move(key);
  c.text = std::move(text);
  c.at_step = at;
  return c;
}
Command Command::set(std::string key, double value, int64_t at) {
  return set(std::move(key), exact(value), at);
}
Command Command::gate(bool closed, int64_t at) {
  Command c;
  c.kind = Kind::Gate;
  c.flag = closed;
  c.at_step = at;
  return c;
}
Command Command::pause(bool paused, int64_t at) {
  Command c;
  c.kind = Kind::Pause;
  c.flag = paused;
  c.at_step = at;
  return c;
}
Command Command::step(int64_t n) {
  Command c;
  c.kind = Kind::Step;
  c.count = n;
  return c;
}
Command Command::reset(std::shared_ptr<const Params> p, int64_t at) {
  Command c;
  c.kind = Kind::Reset;
  c.params = std::move(p);
  c.at_step = at;
  return c;
}
Command Command::set_speed(Speed s, int64_t at) {
  Command c;
  c.kind = Kind::SetSpeed;
  c.speed = s;
  c.at_step = at;
  return c;
}
Command Command::clear_jam(int64_t at) {
  Command c;
  c.kind = Kind::ClearJam;
  c.at_step = at;
  return c;
}
Command Command::hold(int64_t tag, int64_t at) {
  Command c;
  c.kind = Kind::Hold;
  c.count = tag;
  c.at_step = at;
  return c;
}
Command Command::frame_sync(int64_t every_steps) {
  Command c;
  c.kind = Kind::FrameSync;
  c.count = every_steps;
  return c;
}

// ---------------------------------------------------------------------------
// life cycle

Runner::Runner(const Params& p, RunnerOptions o, std::shared_ptr<RunnerFeed> feed)
    : opt_(o), feed_(std::move(feed)) {
  sim_ = std::make_unique<Simulation>(p);
  if (opt_.measure) meas_ = std::make_unique<Measurements>(sim_->params());
  if (feed_) feed_->on_reset(*sim_);
  start_wall_s_ = wall_now_s();
  paused_ = opt_.start_paused;
  speed_ = opt_.speed;
  publish();
}

Runner::~Runner() { stop(); }

void Runner::start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = false;
  }
  thread_ = std::thread([this] {
#ifdef __linux__
    // named, for profilers and top -H
    pthread_setname_np(pthread_self(), "hopper-engine");
#endif
    loop();
  });
}

void Runner::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Runner::post(Command c) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    (c.at_step < 0 ? asap_ : scheduled_).push_back(std::move(c));
  }
  cv_.notify_all();
}

void Runner::post(std::vector<Command> cs) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& c : cs) (c.at_step < 0 ? asap_ : scheduled_).push_back(std::move(c));
  }
  cv_.notify_all();
}

void Runner::release(uint64_t hold_serial) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    released_ = std::max(released_, hold_serial);
  }
  cv_.notify_all();
}

std::vector<JournalEntry> Runner::journal() const {
  std::lock_guard<std::mutex> lock(mu_);
  return journal_;
}

const Snapshot& Runner::latest() {
  if (middle_.load(std::memory_order_acquire) & kFresh) {
    uint32_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = old & 3u;
  }
  return buf_[front_];
}

bool Runner::wait_published(uint64_t after, double timeout_s) const {
  std::unique_lock<std::mutex> lock(pub_mu_);
  return pub_cv_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                          [&] { return published() > after; });
}

// ---------------------------------------------------------------------------
// the engine thread

bool Runner::take_due(std::unique_lock<std::mutex>&, std::vector<Command>& out) {
  out.clear();
  while (!asap_.empty()) {
    out.push_back(std::move(asap_.front()));
    asap_.pop_front();
  }
  // scheduled commands wait while the engine holds: they come after the
  // hold in the script's order
  const int64_t now = sim_->steps();
  while (hold_serial_ == 0 && !scheduled_.empty() && scheduled_.front().at_step <= now) {
    bool is_hold_or_reset = scheduled_.front().kind == Command::Kind::Hold ||
                            scheduled_.front().kind == Command::Kind::Reset;
    out.push_back(std::move(scheduled_.front()));
    scheduled_.pop_front();
    // what follows a hold waits for its release; what follows a reset counts
    // its step from the new start
    if (is_hold_or_reset) break;
  }
  return !out.empty();
}

int64_t Runner::next_event_step() const {
  int64_t next = std::numeric_limits<int64_t>::max();
  const int64_t now = sim_->steps();
  if (!scheduled_.empty()) next = std::min(next, std::max(scheduled_.front().at_step, now + 1));
  if (sync_every_ > 0) {
    next = std::min(next, (now / sync_every_ + 1) * sync_every_);
  }
  if (paused_ && single_steps_ > 0) next = std::min(next, now + single_steps_);
  return next;
}

void Runner::rebuild(const Params& p) {
  // both built before either replaces the old: a ParamError leaves the run as it was
  auto sim = std::make_unique<Simulation>(p);
  std::unique_ptr<Measurements> meas;
  if (opt_.measure) meas = std::make_unique<Measurements>(sim->params());
  sim_ = std::move(sim);
  meas_ = std::move(meas);
  if (feed_) feed_->on_reset(*sim_);
  figures_wall_s_ = -1;
  figures_frames_ = -1;
  figures_ = SnapshotMeasures{};
  ++epoch_;
}

void Runner::clear_jam() {
  // through the measurements when they have found the jam, so that they
  // count the kick and restart their clock; otherwise the same kick directly
  if (meas_ && meas_->jam().wants_kick()) {
    meas_->set_clear_jams(true);
    meas_->clear_jam(*sim_);
    meas_->set_clear_jams(sim_->params().measure.clear_jams);
    return;
  }
  const Params& p = sim_->params();
  const double d0 = p.d0_cm();
  const double r = p.measure.kick_radius_d0 > 0 ? p.measure.kick_radius_d0 * d0
                                                : 0.5 * sim_->wall_shape().outlet_cm + 3.0 * d0;
  sim_->kick_near_outlet(r, p.measure.kick_speed_cm_s);
}

void Runner::apply(const Command& c) {
  bool ok = true;
  bool physics = false;  // worth a journal line
  std::shared_ptr<const Params> reset_params;
  const int64_t at = sim_->steps();  // a reset's entry has the step it ended
  const uint64_t epoch = epoch_;
  try {
    switch (c.kind) {
      case Command::Kind::Set:
        physics = true;
        sim_->set(c.key, c.text);
        break;
      case Command::Kind::Gate:
        physics = true;
        sim_->set_gate(c.flag);
        break;
      case Command::Kind::Pause:
        paused_ = c.flag;
        single_steps_ = 0;
        break;
      case Command::Kind::Step:
        if (paused_) single_steps_ += std::max<int64_t>(0, c.count);
        break;
      case Command::Kind::Reset: {
        physics = true;
        auto q = std::make_shared<Params>(c.params ? *c.params : sim_->params());
        for (const auto& [key, value] : c.overrides) {
          const FieldSpec* f = find_field(key);
          if (!f)
            throw ParamError("unknown parameter '" + key + "'; did you mean '" +
                             closest_key(key) + "'?");
          set_field(*q, *f, value);
        }
        reset_params = q;
        rebuild(*q);
        break;
      }
      case Command::Kind::SetSpeed:
        speed_ = c.speed;
        break;
      case Command::Kind::ClearJam:
        physics = true;
        clear_jam();
        break;
      case Command::Kind::Hold:
        hold_serial_ = ++holds_;
        hold_tag_ = c.count;
        break;
      case Command::Kind::FrameSync:
        sync_every_ = std::max<int64_t>(0, c.count);
        sync_hold_pending_ = false;
        if (sync_every_ > 0 && sim_->steps() % sync_every_ == 0) {
          // already at a frame step: this one is the first frame; a hold in
          // place (a script's) keeps its tag, and the frame hold follows it
          if (hold_serial_ == 0) {
            hold_serial_ = ++holds_;
            hold_tag_ = -1;
          } else {
            sync_hold_pending_ = true;
          }
        }
        break;
    }
  } catch (const std::exception& e) {
    ok = false;
    error_ = e.what();
    ++error_serial_;
  }
  ++applied_;
  dirty_ = true;
  if (physics && opt_.journal) {
    std::lock_guard<std::mutex> lock(mu_);
    journal_.push_back({epoch, at, c, ok});
    if (reset_params) {
      journal_.back().command.params = reset_params;
      journal_.back().command.overrides.clear();
    }
  }
}

void Runner::loop() {
  in_loop_ = true;
  std::vector<Command> due;
  bool anchor = true;
  while (true) {
    int64_t limit = 0;
    {
      std::unique_lock<std::mutex> lock(mu_);
      if (stop_) break;
      if (hold_serial_ != 0 && released_ >= hold_serial_) {
        hold_serial_ = 0;
        hold_tag_ = -1;
        dirty_ = true;
        anchor = true;
        if (sync_hold_pending_) {
          sync_hold_pending_ = false;
          hold_serial_ = ++holds_;
        }
      }
      take_due(lock, due);
      if (due.empty()) {
        const bool can_step = hold_serial_ == 0 && (!paused_ || single_steps_ > 0);
        if (!can_step) {
          if (dirty_) {
            lock.unlock();
            publish();
            continue;
          }
          cv_.wait(lock, [&] {
            return stop_ || !asap_.empty() || (hold_serial_ != 0 && released_ >= hold_serial_) ||
                   (hold_serial_ == 0 && !scheduled_.empty() &&
                    scheduled_.front().at_step <= sim_->steps());
          });
          anchor = true;
          continue;
        }
        limit = next_event_step();
      }
    }
    if (!due.empty()) {
      for (size_t k = 0; k < due.size(); ++k) {
        // a hold made by this batch (frame sync) stops the scheduled
        // commands behind it: back to the front of their queue, in order
        if (hold_serial_ != 0 && due[k].at_step >= 0) {
          std::lock_guard<std::mutex> lock(mu_);
          scheduled_.insert(scheduled_.begin(), std::make_move_iterator(due.begin() + static_cast<long>(k)),
                            std::make_move_iterator(due.end()));
          break;
        }
        apply(due[k]);
      }
      // the burst starts after the commands have been seen
      anchor = true;
      continue;
    }

    // pacing: how far the wall clock allows the simulation to go
    const double dt = sim_->params().run.dt_s;
    double now = wall_now_s();
    if (anchor) {
      anchor_wall_s_ = now;
      anchor_step_ = sim_->steps();
      anchor = false;
    }
    int64_t allowed = std::numeric_limits<int64_t>::max();
    if (!speed_.max()) {
      const double steps_per_wall_s = speed_.ratio / dt;
      allowed = anchor_step_ + static_cast<int64_t>(std::floor((now - anchor_wall_s_) *
                                                                steps_per_wall_s));
      if (static_cast<double>(allowed - sim_->steps()) > kMaxLagS * steps_per_wall_s) {
        anchor_wall_s_ = now;
        anchor_step_ = sim_->steps();
        allowed = sim_->steps() + 1;
      }
      if (allowed <= sim_->steps()) {
        // ahead of the clock: sleep until the next step is due, a command
        // arrives or a snapshot is due
        double wake = anchor_wall_s_ +
                      static_cast<double>(sim_->steps() + 1 - anchor_step_) / steps_per_wall_s;
        const double publish_due = last_publish_wall_s_ + opt_.publish_interval_s;
        if (dirty_ && now >= publish_due) publish();
        if (dirty_) wake = std::min(wake, publish_due);
        wake = std::min(wake, now + kMaxSleepS);
        std::unique_lock<std::mutex> lock(mu_);
        cv_.wait_for(lock, std::chrono::duration<double>(std::max(0.0, wake - now)),
                     [&] { return stop_ || !asap_.empty(); });
        continue;
      }
    }
    limit = std::min(limit, allowed);

    // the burst: up to the next event, the clock's limit, or the next snapshot
    const double publish_at = last_publish_wall_s_ + opt_.publish_interval_s;
    while (sim_->steps() < limit) {
      // in batches (every step observed: Measurements::advance), each of
      // as many steps as the last one's pace fits before the snapshot
      int64_t want = limit - sim_->steps();
      const double c0 = wall_now_s();
      want = step_wall_s_ > 0
                 ? std::clamp<int64_t>(static_cast<int64_t>((publish_at - c0) / step_wall_s_), 1, want)
                 : 1;
      const int64_t in0 = sim_->in_hopper();
      int64_t done = 0;
      if (meas_) {
        done = meas_->advance(*sim_, want);
        // measure.clear_jams: the run kicks a jam as soon as it is found
        // (the detector moves only at a frame's close, a batch's last step)
        if (meas_->jam().wants_kick()) meas_->clear_jam(*sim_);
      } else {
        done = sim_->run_batch(want);
      }
      const double c1 = wall_now_s();
      step_wall_s_ = (c1 - c0) / static_cast<double>(done);
      total_steps_ += done;
      // (the grains in the hopper after each step: those at the batch's
      // start but after its last)
      total_particle_steps_ += static_cast<double>(in0) * static_cast<double>(done - 1) +
                               static_cast<double>(sim_->in_hopper());
      steps_done_.fetch_add(done, std::memory_order_relaxed);
      dirty_ = true;
      if (paused_ && single_steps_ > 0) single_steps_ -= std::min(single_steps_, done);
      if (c1 >= publish_at) break;
      std::lock_guard<std::mutex> lock(mu_);
      if (stop_ || !asap_.empty()) break;
    }
    if (sync_every_ > 0 && sim_->steps() % sync_every_ == 0 && hold_serial_ == 0) {
      hold_serial_ = ++holds_;
      hold_tag_ = -1;
    }
    if (hold_serial_ != 0 || (paused_ && single_steps_ == 0) ||
        wall_now_s() >= publish_at)
      publish();
  }
  publish();
}

// ---------------------------------------------------------------------------
// publication

void Runner::publish() {
  const double t0 = wall_now_s();
  Snapshot& s = buf_[back_];
  fill(s);
  publish_s_ += wall_now_s() - t0;
  uint32_t old = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel);
  back_ = old & 3u;
  {
    std::lock_guard<std::mutex> lock(pub_mu_);
    published_.fetch_add(1, std::memory_order_acq_rel);
  }
  pub_cv_.notify_all();
  dirty_ = false;
}

void Runner::fill(Snapshot& s) {
  const Simulation& sim = *sim_;
  const double now = wall_now_s();
  last_publish_wall_s_ = now;

  // the buffer still holds what it got three publications ago: arrays that
  // have not changed since are not copied again
  const bool same_run = s.epoch == epoch_ && s.serial > 0;
  s.serial = published_.load(std::memory_order_relaxed) + 1;
  s.epoch = epoch_;
  s.step = sim.steps();
  s.time_s = sim.time_s();
  s.commands_applied = applied_;
  s.paused = paused_ && single_steps_ == 0;
  s.speed = speed_;
  s.hold_serial = hold_serial_;
  s.hold_tag = hold_tag_;
  s.params = sim.params();
  s.shape = sim.wall_shape();
  s.target = sim.wall_target();
  s.container_width_cm = sim.hopper().width_cm();
  s.container_height_cm = sim.hopper().height_cm();
  s.outlet_edge_x_cm = sim.hopper().outlet_edge_x(sim.wall_shape());

  const Grains& g = sim.grains();
  const size_t n = g.size();
  auto copy = [n](const BigVector<double>& from, std::vector<float>& to) {
    to.resize(n);
    for (size_t i = 0; i < n; ++i) to[i] = static_cast<float>(from[i]);
  };
  copy(g.x, s.grains.x);
  copy(g.y, s.grains.y);
  copy(g.vx, s.grains.vx);
  copy(g.vy, s.grains.vy);
  copy(g.omega, s.grains.omega);
  copy(g.d, s.grains.d);
  s.grains.layer.assign(g.layer.begin(), g.layer.end());
  s.grains.id.assign(g.id.begin(), g.id.end());

  const WallGrains& w = sim.walls();
  s.walls.x.resize(w.size());
  s.walls.y.resize(w.size());
  s.walls.d.resize(w.size());
  for (size_t k = 0; k < w.size(); ++k) {
    s.walls.x[k] = static_cast<float>(w.x[k]);
    s.walls.y[k] = static_cast<float>(w.y[k]);
    s.walls.d[k] = static_cast<float>(w.d[k]);
  }

  // contacts: the pairs' normal force by the contact law at the present state;
  // wall contacts from their elastic part (the list keeps no wall force)
  s.contacts.clear();
  if (opt_.contacts) {
    const NeighborList& L = sim.neighbors();
    const double Y = sim.params().contact.Y_g_s2;
    if (L.row.size() == n + 1) {
      for (size_t i = 0; i < n; ++i) {
        for (uint32_t k = L.row[i]; k < L.row[i + 1]; ++k) {
          uint32_t j = L.col[k];
          double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
          double R = 0.5 * (g.d[i] + g.d[j]);
          double r2 = dx * dx + dy * dy;
          if (r2 >= R * R || r2 <= 0) continue;
          const double fn = sim.pair_normal_force(k);
          s.contacts.push_back({static_cast<uint32_t>(i), j, static_cast<float>(std::max(0.0, fn)),
                                false});
        }
      }
    }
    if (L.wrow.size() == n + 1) {
      for (size_t i = 0; i < n; ++i) {
        for (uint32_t k = L.wrow[i]; k < L.wrow[i + 1]; ++k) {
          uint32_t wk = L.wcol[k];
          if (wk >= w.size()) continue;
          double dx = w.x[wk] - g.x[i], dy = w.y[wk] - g.y[i];
          double R = 0.5 * (g.d[i] + w.d[wk]);
          double r2 = dx * dx + dy * dy;
          if (r2 >= R * R) continue;
          s.contacts.push_back({static_cast<uint32_t>(i), wk,
                                static_cast<float>(Y * (R - std::sqrt(r2))), true});
        }
      }
    }
  }

  // rates over the last half second of wall time
  samples_.push_back({now, total_steps_, total_particle_steps_});
  while (samples_.size() > 2 && samples_[1].wall_s < now - kRateWindowS) samples_.pop_front();
  SnapshotStats& st = s.stats;
  const Sample& a = samples_.front();
  const double span = now - a.wall_s;
  if (span > 1e-3 && !(paused_ && single_steps_ == 0)) {
    st.steps_per_s = static_cast<double>(total_steps_ - a.steps) / span;
    st.particle_steps_per_s = (total_particle_steps_ - a.particle_steps) / span;
  } else {
    st.steps_per_s = st.particle_steps_per_s = 0;
  }
  st.realtime_ratio = st.steps_per_s * sim.params().run.dt_s;
  st.total = sim.total();
  st.in_hopper = sim.in_hopper();
  st.removed = sim.removed();
  st.passed = sim.passed();
  st.reinserted = sim.reinserted();
  st.kinetic_energy_erg = sim.kinetic_energy_erg();
  st.contacts = opt_.contacts ? static_cast<int64_t>(s.contacts.size()) : sim.contact_count();
  st.max_overlap_d0 = sim.max_overlap_cm() / sim.params().d0_cm();

  st.total_steps = total_steps_;
  st.total_particle_steps = total_particle_steps_;
  st.wall_s = now - start_wall_s_;
  st.publish_s = publish_s_;
  st.engine_cpu_s = in_loop_ ? thread_cpu_s() : 0.0;

  // the figures computed on demand are refreshed now and then (and at
  // every hold or pause, so that a held frame shows its own)
  const bool settled = hold_serial_ != 0 || (paused_ && single_steps_ == 0);
  const bool figures = meas_ && meas_->frames() != figures_frames_ &&
                       (settled || now - figures_wall_s_ >= opt_.figures_interval_s);
  fill_measures(s.measures, figures, same_run);
  if (figures) {
    figures_wall_s_ = now;
    figures_frames_ = meas_->frames();
  }
  if (feed_) feed_->fill(sim, meas_.get(), s);

  s.error = error_;
  s.error_serial = error_serial_;
}

void Runner::fill_measures(SnapshotMeasures& m, bool figures, bool same_run) {
  if (!meas_) {
    m = SnapshotMeasures{};
    return;
  }
  const Measurements& M = *meas_;
  const Simulation& sim = *sim_;
  const double d0 = sim.params().d0_cm();
  const bool new_frames = !same_run || !m.valid || m.frames != M.frames();
  m.valid = true;
  m.frames = M.frames();
  m.frame_s = M.frame_interval_s();

  const BoxGrid& g = M.grid();
  m.cols = g.cols;
  m.rows = g.rows;
  m.x0_cm = g.x0_cm;
  m.y0_cm = g.y0_cm;
  m.box_cm = g.box_cm;
  if (new_frames) m.density.assign(M.frame().begin(), M.frame().end());
  // centres per box in a hexagonal packing of d0 grains
  m.dense_count = g.box_cm * g.box_cm / (0.5 * std::sqrt(3.0) * d0 * d0);

  if (new_frames) {
    const SpaceTimePlot& sp = M.spacetime();
    const size_t cols =
        std::min(sp.ring_size(), static_cast<size_t>(std::max(0, opt_.space_time_columns)));
    const size_t first = sp.ring_size() - cols;
    const size_t rows = static_cast<size_t>(sp.rows());
    m.st_rows = sp.rows();
    m.st_cols = static_cast<int>(cols);
    m.st_t0_s = cols ? sp.ring_time_s(first) : 0.0;
    m.space_time.resize(cols * rows);
    for (size_t c = 0; c < cols; ++c)
      std::copy_n(sp.ring_column(first + c), rows, &m.space_time[c * rows]);
  }

  m.probe_height_d0 = M.probe_height_d0();
  m.probe_x_cm = M.boxes().probe_x_cm();
  m.probe_y_cm = M.boxes().probe_y_cm();
  if (new_frames) {
    const size_t np = std::min(M.frame_times_s().size(), M.probe_series().size());
    m.probe_t_s.assign(M.frame_times_s().begin(), M.frame_times_s().begin() + np);
    m.probe_count.assign(M.probe_series().begin(), M.probe_series().begin() + np);
    const Discharge& dc = M.discharge();
    m.discharge_t_s.assign(dc.t_s().begin(), dc.t_s().end());
    m.discharge_passed.resize(dc.passed().size());
    for (size_t i = 0; i < dc.passed().size(); ++i)
      m.discharge_passed[i] = static_cast<double>(dc.passed()[i]);
  }

  const JamDetector& jam = M.jam();
  m.flow_state = to_string(jam.state());
  m.jammed = jam.state() == FlowState::Jammed;
  m.since_last_out_s = jam.since_last_out_s(sim.time_s());
  m.jams = static_cast<int64_t>(jam.jams().size());
  m.kicks = jam.kicks();
  m.remaining = M.remaining();

  if (figures) {
    SnapshotMeasures& f = figures_;
    f.figures_time_s = sim.time_s();
    try {
      Spectrum sp = M.spectrum();
      f.f_hz = sp.f_hz;
      f.power = sp.power;
      f.fit_ok = sp.fit.ok;
      f.alpha = sp.fit.alpha;
      f.alpha_err = sp.fit.alpha_err;
      f.log10_p_at_1hz = sp.fit.log10_p_at_1hz;
      f.fit_fmin_hz = sp.fit.fmin_hz;
      f.fit_fmax_hz = sp.fit.fmax_hz;
      f.fit_decades = sp.fit.decades;
      f.segments = sp.segments;
      f.spectrum_note = sp.empty() ? "the probe series is too short for a spectrum yet"
                                   : sp.fit.why;
    } catch (const std::exception& e) {
      f.f_hz.clear();
      f.power.clear();
      f.fit_ok = false;
      f.spectrum_note = e.what();
    }
    RateFit rf = M.flow_rate();
    f.rate_ok = rf.ok;
    f.rate_per_s = rf.rate_per_s;
    f.rate_err_per_s = rf.err_per_s;
    f.rate_t0_s = rf.t0_s;
    f.rate_t1_s = rf.t1_s;
    f.rate_g_per_s = rf.rate_per_s * M.mean_grain_mass_g();
    StagnantSummary ss = M.stagnant();
    f.stagnant = ss.stagnant;
    f.stagnant_near_walls = ss.near_walls;
    f.stagnant_in_zones = ss.in_wall_zones;
    ContrastResult cr = M.contrast();
    f.contrast_ok = cr.ok;
    f.contrast = cr.contrast;
    f.contrast_noise = cr.poisson;
    f.contrast_ratio = cr.ratio;
  }
  // every buffer gets the cached figures, so that they never step back
  const SnapshotMeasures& f = figures_;
  m.figures_time_s = f.figures_time_s;
  m.f_hz = f.f_hz;
  m.power = f.power;
  m.fit_ok = f.fit_ok;
  m.alpha = f.alpha;
  m.alpha_err = f.alpha_err;
  m.log10_p_at_1hz = f.log10_p_at_1hz;
  m.fit_fmin_hz = f.fit_fmin_hz;
  m.fit_fmax_hz = f.fit_fmax_hz;
  m.fit_decades = f.fit_decades;
  m.segments = f.segments;
  m.spectrum_note = f.spectrum_note;
  m.rate_ok = f.rate_ok;
  m.rate_per_s = f.rate_per_s;
  m.rate_err_per_s = f.rate_err_per_s;
  m.rate_t0_s = f.rate_t0_s;
  m.rate_t1_s = f.rate_t1_s;
  m.rate_g_per_s = f.rate_g_per_s;
  m.stagnant = f.stagnant;
  m.stagnant_near_walls = f.stagnant_near_walls;
  m.stagnant_in_zones = f.stagnant_in_zones;
  m.contrast_ok = f.contrast_ok;
  m.contrast = f.contrast;
  m.contrast_noise = f.contrast_noise;
  m.contrast_ratio = f.contrast_ratio;
}

// ---------------------------------------------------------------------------
// the journal as a script

std::string journal_text(const std::vector<JournalEntry>& journal, const Params& initial) {
  std::ostringstream out;
  out << "# the live changes of a session, at the steps where they took effect;\n"
         "# run it on the same preset to see the same flow again\n";
  Params cur = initial;
  for (const JournalEntry& e : journal) {
    if (!e.ok) continue;
    const Command& c = e.command;
    out << "at " << e.step << " steps ";
    switch (c.kind) {
      case Command::Kind::Set: {
        out << "set " << c.key << " " << c.text << "\n";
        if (const FieldSpec* f = find_field(c.key)) set_field(cur, *f, c.text);
        break;
      }
      case Command::Kind::Gate:
        out << "gate " << (c.flag ? "close" : "open") << "\n";
        cur.hopper.gate_closed = c.flag;
        break;
      case Command::Kind::ClearJam:
        out << "clear_jam\n";
        break;
      case Command::Kind::Reset: {
        out << "reset";
        if (c.params) {
          for (const FieldSpec& f : param_table()) {
            if (f.kind == FieldKind::Text) continue;
            double a = field_value(cur, f), b = field_value(*c.params, f);
            if (a == b) continue;
            std::string v = f.kind == FieldKind::Real ? exact(b) : field_to_string(*c.params, f);
            out << " " << f.key << "=" << v;
          }
          cur = *c.params;
        }
        out << "\n";
        break;
      }
      default:
        out << "\n";
        break;
    }
  }
  return out.str();
}

}  // namespace hopper
