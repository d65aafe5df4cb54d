#include "engine/density_boxes.h"
#include "engine/target_clones.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace hopper {

BoxGrid BoxGrid::over_container(double width_cm, double height_cm, double box_cm) {
  if (!(box_cm > 0) || !(width_cm > 0) || !(height_cm > 0))
    throw std::invalid_argument("density boxes: box side " + std::to_string(box_cm) +
                                " cm over a container " + std::to_string(width_cm) + " x " +
                                std::to_string(height_cm) + " cm; all must be > 0");
  BoxGrid g;
  g.box_cm = box_cm;
  // columns c = -C..C centred at c·b cover [-W/2, W/2]
  const int C = static_cast<int>(std::ceil(std::max(0.0, 0.5 * width_cm - 0.5 * box_cm) / box_cm));
  g.cols = 2 * C + 1;
  g.axis_col = C;
  g.x0_cm = -(C + 0.5) * box_cm;
  g.y0_cm = 0.0;
  g.rows = std::max(1, static_cast<int>(std::ceil(height_cm / box_cm)));
  return g;
}

long BoxGrid::cell_of(double x, double y) const {
  // the same arithmetic as DensityBoxes::add_sample (scaled, shifted by one,
  // truncated), so that both agree on every edge to the last bit
  const double ib = 1.0 / box_cm;
  const double fx = (x - x0_cm) * ib + 1.0, fy = (y - y0_cm) * ib + 1.0;
  if (!(fx >= 1.0 && fx < cols + 1.0 && fy >= 1.0 && fy < rows + 1.0)) return -1;
  return (static_cast<long>(fy) - 1) * cols + (static_cast<long>(fx) - 1);
}

DensityBoxes::DensityBoxes(const BoxGrid& grid, int samples_per_frame)
    : grid_(grid), spf_(samples_per_frame), inv_box_(1.0 / grid.box_cm) {
  if (grid_.cols < 1 || grid_.rows < 1 || !(grid_.box_cm > 0))
    throw std::invalid_argument("density boxes: empty grid");
  if (samples_per_frame < 1)
    throw std::invalid_argument("density boxes: samples per frame " +
                                std::to_string(samples_per_frame) + "; allowed: >= 1");
  if (grid_.cells() >= static_cast<size_t>(INT32_MAX))
    throw std::invalid_argument("density boxes: " + std::to_string(grid_.cells()) +
                                " boxes; allowed: fewer than 2^31");
  acc_.assign(grid_.cells() + 1, 0);
}

void DensityBoxes::set_probe(double y_cm) {
  next_probe_y_ = y_cm;
  if (in_frame_ == 0) probe_y_ = y_cm;
}

namespace {

// The box of every centre, and where it is against the probe's rows, in a
// loop without branches so that it vectorises (and runs the AVX-512 or AVX2
// clone where the processor has it: the results are integers from the same
// IEEE operations on each). Coordinates are scaled to boxes and shifted by
// one, so that after clamping into [0, cells + 1] truncation is floor and
// the conversion to int is exact and defined; centres outside the grid (and
// NaN) go to the spare slot `outside`. The probe is a box of the axis
// column: a centre is in it when its column is the axis and its row against
// the probe box is 1 (0 below, 1 inside, 2 above). Returns the number of
// centres in the probe.
HOPPER_CLONES
uint32_t locate(const double* __restrict__ x, const double* __restrict__ y, size_t n,
                int32_t* __restrict__ idx, double x0, double y0, double ib, int32_t cols,
                int32_t rows, int32_t outside, int32_t axis, double py0) {
  const double cx1 = cols + 1.0, cy1 = rows + 1.0;
  uint32_t in_probe = 0;
  for (size_t i = 0; i < n; ++i) {
    double fx = (x[i] - x0) * ib + 1.0, fy = (y[i] - y0) * ib + 1.0;
    fx = fx > 0.0 ? fx : 0.0;
    fx = fx < cx1 ? fx : cx1;
    fy = fy > 0.0 ? fy : 0.0;
    fy = fy < cy1 ? fy : cy1;
    const int32_t ix = static_cast<int32_t>(fx) - 1, iy = static_cast<int32_t>(fy) - 1;
    const bool in = (static_cast<uint32_t>(ix) < static_cast<uint32_t>(cols)) &
                    (static_cast<uint32_t>(iy) < static_cast<uint32_t>(rows));
    idx[i] = in ? iy * cols + ix : outside;
    double gy = (y[i] - py0) * ib + 1.0;
    gy = gy > 0.0 ? gy : 0.0;
    gy = gy < 3.0 ? gy : 3.0;
    in_probe += (ix == axis) & (static_cast<int32_t>(gy) == 1);
  }
  return in_probe;
}

}  // namespace

uint32_t DensityBoxes::count_into(uint32_t* acc, const double* x, const double* y,
                                  size_t n) const {
  // in chunks whose boxes stay in the L1 cache between the two loops (a
  // large hopper's boxes of every centre at once would go out to memory and
  // back)
  constexpr size_t kChunk = 512;
  alignas(64) int32_t idx[kChunk];
  uint32_t in_probe = 0;
  for (size_t b = 0; b < n; b += kChunk) {
    const size_t m = std::min(kChunk, n - b);
    in_probe += locate(x + b, y + b, m, idx, grid_.x0_cm, grid_.y0_cm, inv_box_, grid_.cols,
                       grid_.rows, static_cast<int32_t>(grid_.cells()), grid_.axis_col,
                       probe_y_ - 0.5 * grid_.box_cm);
    for (size_t i = 0; i < m; ++i) ++acc[idx[i]];
  }
  return in_probe;
}

bool DensityBoxes::add_sample(const double* x, const double* y, size_t n) {
  probe_acc_ += count_into(acc_.data(), x, y, n);
  if (++in_frame_ < spf_) return false;

  // close the frame (with the parts' counts)
  const size_t cells = grid_.cells();
  for (std::vector<uint32_t>& part : parts_) {
    for (size_t k = 0; k < cells; ++k) acc_[k] += part[k];
    probe_acc_ += part[cells + 1];
    std::fill(part.begin(), part.end(), 0u);
  }
  const float inv = 1.0f / static_cast<float>(spf_);
  frame_.resize(cells);
  for (size_t k = 0; k < frame_.size(); ++k) frame_[k] = static_cast<float>(acc_[k]) * inv;
  std::fill(acc_.begin(), acc_.end(), 0u);
  probe_frame_ = static_cast<double>(probe_acc_) / spf_;
  probe_frame_y_ = probe_y_;
  probe_acc_ = 0;
  in_frame_ = 0;
  ++frames_;
  probe_y_ = next_probe_y_;
  return true;
}

void DensityBoxes::set_parts(int parts) {
  if (parts < 1 || parts > 256)
    throw std::invalid_argument("density boxes: " + std::to_string(parts) +
                                " parts; allowed: 1 to 256");
  if (static_cast<size_t>(parts) == parts_.size()) return;
  // (a part's counts already added stay in the frame)
  const size_t cells = grid_.cells();
  for (std::vector<uint32_t>& part : parts_) {
    for (size_t k = 0; k < cells; ++k) acc_[k] += part[k];
    probe_acc_ += part[cells + 1];
  }
  parts_.assign(static_cast<size_t>(parts), std::vector<uint32_t>(cells + 2, 0u));
}

void DensityBoxes::add_part(int part, const double* x, const double* y, size_t n) {
  std::vector<uint32_t>& acc = parts_.at(static_cast<size_t>(part));
  acc[grid_.cells() + 1] += count_into(acc.data(), x, y, n);
}

void DensityBoxes::count_samples(int k) {
  if (k < 0 || k > samples_before_close())
    throw std::invalid_argument("density boxes: " + std::to_string(k) +
                                " samples counted with " + std::to_string(samples_before_close()) +
                                " before the frame's close; allowed: 0 to that");
  in_frame_ += k;
}

void DensityBoxes::discard_partial() {
  std::fill(acc_.begin(), acc_.end(), 0u);
  for (std::vector<uint32_t>& part : parts_) std::fill(part.begin(), part.end(), 0u);
  probe_acc_ = 0;
  in_frame_ = 0;
  probe_y_ = next_probe_y_;
}

SpaceTimePlot::SpaceTimePlot(int rows, size_t ring_columns, bool keep_all)
    : rows_(rows), cap_(std::max<size_t>(1, ring_columns)), keep_all_(keep_all) {
  ring_.assign(cap_ * static_cast<size_t>(rows_), 0.0f);
  ring_t_.assign(cap_, 0.0);
}

void SpaceTimePlot::add(const float* column, double t_s) {
  const size_t R = static_cast<size_t>(rows_);
  const size_t slot = added_ % cap_;
  std::copy(column, column + R, ring_.begin() + static_cast<long>(slot * R));
  ring_t_[slot] = t_s;
  if (keep_all_) {
    all_.insert(all_.end(), column, column + R);
    all_t_.push_back(t_s);
  }
  ++added_;
}

const float* SpaceTimePlot::ring_column(size_t i) const {
  const size_t first = added_ > cap_ ? added_ % cap_ : 0;
  return ring_.data() + ((first + i) % cap_) * static_cast<size_t>(rows_);
}

double SpaceTimePlot::ring_time_s(size_t i) const {
  const size_t first = added_ > cap_ ? added_ % cap_ : 0;
  return ring_t_[(first + i) % cap_];
}

}  // namespace hopper
