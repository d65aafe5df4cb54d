// DensityBoxes: the paper's density field, as counts of grain centres in
// square boxes averaged over a run of consecutive samples (one "frame").
//
// The grid is laid over the container so that one column of boxes is
// centred on the hopper axis (x = 0): that column is the space–time plot's.
// Rows start at the outlet (y = 0) and go up to the container's top. The
// probe is one more box of the axis column, centred at a chosen height; it
// is not tied to the grid's rows, so that its height is exactly what the
// user asked for. A box's count is of centres only (a grain counts in the
// one box that holds its centre; a centre on an edge belongs to the box
// above / to the right), so the packing fraction is an estimate: mean count
// × mean grain area / box area.
//
// The per-sample path is one pass over the centres with integer increments
// and no allocation (nor scratch of its own, whatever the grain count); a frame is closed every `samples_per_frame` samples.
// Fed from raw arrays, so that a simulation (one sample per step), a LAMMPS
// dump (one sample per frame) and the live engine thread all use it alike.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hopper {

struct BoxGrid {
  double box_cm = 0;       // side of a box
  double x0_cm = 0;        // left edge of column 0
  double y0_cm = 0;        // bottom edge of row 0
  int cols = 0, rows = 0;
  int axis_col = 0;        // the column centred on x = 0

  // a grid over a container W wide and H high, with the outlet's centre at
  // the origin: an odd number of columns, the middle one on the axis
  static BoxGrid over_container(double width_cm, double height_cm, double box_cm);

  size_t cells() const { return static_cast<size_t>(cols) * static_cast<size_t>(rows); }
  // index of the box holding (x, y), row-major from the bottom row; -1 outside
  long cell_of(double x_cm, double y_cm) const;
  double x_center_cm(int col) const { return x0_cm + (col + 0.5) * box_cm; }
  double y_center_cm(int row) const { return y0_cm + (row + 0.5) * box_cm; }
};

class DensityBoxes {
 public:
  DensityBoxes(const BoxGrid& grid, int samples_per_frame);

  // counts the centres of one sample; true when it closed a frame
  bool add_sample(const double* x_cm, const double* y_cm, size_t n);
  // One sample counted in parts, for a simulation whose threads each count
  // their own grains (Simulation::run_batch): add_part() counts some of a
  // sample's centres into part `part`'s counts (0 <= part < parts(); calls
  // of different parts may run at once, on threads of their own), and
  // count_samples(k) then counts the k samples so added as samples of the
  // frame being built; it never closes a frame (k < samples_before_close()),
  // the frame's last sample comes by add_sample(). The parts' counts join
  // the frame's at its close, in integers: the same frame, whatever the
  // split. set_parts() sizes the parts (0 at the start; refused with
  // std::invalid_argument outside 1..256).
  void set_parts(int parts);
  int parts() const { return static_cast<int>(parts_.size()); }
  void add_part(int part, const double* x_cm, const double* y_cm, size_t n);
  void count_samples(int k);
  int samples_before_close() const { return spf_ - 1 - in_frame_; }

  // the probe box: the box of the axis column whose centre is at height y
  // (not tied to the grid's rows); a move takes effect at the next frame so
  // that no frame mixes two heights
  void set_probe(double y_cm);
  double probe_y_cm() const { return probe_y_; }
  double probe_x_cm() const { return grid_.x_center_cm(grid_.axis_col); }   // the axis, 0

  const BoxGrid& grid() const { return grid_; }
  int samples_per_frame() const { return spf_; }
  int samples_in_frame() const { return in_frame_; }   // of the frame being built
  int64_t frames() const { return frames_; }           // frames closed so far

  // the last closed frame: mean count of centres per box, row-major from the
  // bottom row (empty before the first frame)
  const std::vector<float>& frame() const { return frame_; }
  // mean count in the probe box over the last closed frame, and where the
  // probe was during it
  double probe_count() const { return probe_frame_; }
  double probe_frame_y_cm() const { return probe_frame_y_; }

  // forget the frame being built (samples since the last closed frame)
  void discard_partial();

 private:
  BoxGrid grid_;
  int spf_;
  double inv_box_;
  // counts `n` centres into acc (its spare slot last: centres outside the
  // grid), returns those in the probe
  uint32_t count_into(uint32_t* acc, const double* x, const double* y, size_t n) const;

  std::vector<uint32_t> acc_;        // centres per box over the frame being built, + a spare slot
  // add_part()'s counts, as acc_, and each part's probe count after them
  std::vector<std::vector<uint32_t>> parts_;
  std::vector<float> frame_;
  uint32_t probe_acc_ = 0;
  int in_frame_ = 0;
  int64_t frames_ = 0;
  double probe_y_ = 0, next_probe_y_ = 0;
  double probe_frame_ = 0, probe_frame_y_ = 0;
};

// The space–time plot (paper Fig. 2): the axis column's boxes, bottom to
// top, one column per density frame. A bounded ring of the latest columns
// for live display, and, when asked for, every column (headless runs).
class SpaceTimePlot {
 public:
  SpaceTimePlot(int rows, size_t ring_columns, bool keep_all);

  void add(const float* column, double t_s);

  int rows() const { return rows_; }
  size_t added() const { return added_; }
  // the ring: the last min(capacity, added) columns, oldest first
  size_t ring_size() const { return std::min(added_, cap_); }
  size_t ring_capacity() const { return cap_; }
  const float* ring_column(size_t i) const;
  double ring_time_s(size_t i) const;
  // every column (empty unless keep_all), column after column
  bool keeps_all() const { return keep_all_; }
  const std::vector<float>& all() const { return all_; }
  const std::vector<double>& all_times_s() const { return all_t_; }

 private:
  int rows_;
  size_t cap_;
  bool keep_all_;
  size_t added_ = 0;
  std::vector<float> ring_;
  std::vector<double> ring_t_;
  std::vector<float> all_;
  std::vector<double> all_t_;
};

}  // namespace hopper
