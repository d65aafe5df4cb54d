#include "engine/team_split.h"

#include <algorithm>
#include <cmath>

namespace hopper {

std::vector<size_t> even_cuts(size_t blocks, int threads) {
  const size_t T = static_cast<size_t>(std::max(threads, 1));
  std::vector<size_t> cuts(T + 1);
  for (size_t t = 0; t <= T; ++t) cuts[t] = blocks * t / T;
  return cuts;
}

std::vector<size_t> rescale_cuts(const std::vector<size_t>& cuts, size_t blocks) {
  const size_t T = cuts.size() - 1, old = cuts.back();
  if (old == 0) return even_cuts(blocks, static_cast<int>(T));
  std::vector<size_t> out(T + 1);
  for (size_t t = 0; t <= T; ++t) out[t] = cuts[t] * blocks / old;   // 0 and blocks at the ends
  return out;
}

std::vector<size_t> balance_cuts(const std::vector<size_t>& cuts, const std::vector<double>& busy,
                                 double gain) {
  const size_t T = cuts.size() - 1;
  if (T < 2 || busy.size() != T || cuts.back() < T) return cuts;
  std::vector<double> per_block(T);   // time a block
  double rate = 0, longest = 0;
  for (size_t t = 0; t < T; ++t) {
    const size_t nb = cuts[t + 1] - cuts[t];
    if (nb == 0 || !(busy[t] > 0) || !std::isfinite(busy[t])) return cuts;
    per_block[t] = busy[t] / static_cast<double>(nb);
    rate += 1.0 / per_block[t];
    longest = std::max(longest, busy[t]);
  }
  // each thread's share of the blocks for equal times, half-way there,
  // summed and rounded at each cut
  const double blocks = static_cast<double>(cuts.back());
  std::vector<size_t> out(T + 1);
  out[0] = 0;
  double at = 0;
  for (size_t t = 0; t + 1 < T; ++t) {
    const double now = static_cast<double>(cuts[t + 1] - cuts[t]);
    const double even = blocks * (1.0 / per_block[t]) / rate;
    at += 0.5 * (now + even);
    // (every thread keeps a block at least, so that its time stays measured)
    out[t + 1] = std::clamp(static_cast<size_t>(std::llround(std::max(at, 0.0))), out[t] + 1,
                            cuts.back() - (T - 1 - t));
  }
  out[T] = cuts.back();
  double predicted = 0;
  for (size_t t = 0; t < T; ++t)
    predicted = std::max(predicted, per_block[t] * static_cast<double>(out[t + 1] - out[t]));
  return predicted < (1.0 - gain) * longest ? out : cuts;
}

}  // namespace hopper
