#include "model/fusion.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"

namespace msnav::model {

SafeMask obstacle_mask(const ModelParams& p, std::span<const double> ranges) {
  SafeMask safe{};
  const int beams = static_cast<int>(ranges.size());
  const double half = 0.5 * deg_to_rad(p.obstacle_sector_deg);
  const double spacing = kTwoPi / beams;
  const int reach = static_cast<int>(2 * half / spacing) + 1;
  for (int k = 0; k < kHeadings; ++k) {
    // centred: [theta_k - half, theta_k + half]. from_heading: the code's beams 90k..90k+89
    // of its clockwise bearing, i.e. the beams from theta_k clockwise, [theta_k - 2 half + one beam, theta_k].
    const bool from_heading = p.obstacle_sector == ObstacleSector::from_heading;
    const double mid = from_heading ? basis_heading(k) - half + 0.5 * spacing : basis_heading(k);
    const double width = from_heading ? half - 0.5 * spacing : half;
    const int centre = static_cast<int>(std::lround(mid / spacing));
    double nearest = 1e300;
    for (int d = -reach; d <= reach; ++d) {
      const int j = ((centre + d) % beams + beams) % beams;
      if (std::abs(wrap_angle(spacing * j - mid)) <= width + 1e-9) nearest = std::min(nearest, ranges[j]);
    }
    safe[k] = nearest >= p.d_safe;
  }
  return safe;
}

Fusion fuse(const ModelParams& p, const std::vector<HeadingArray>& q, const std::vector<bool>& allowed) {
  const std::size_t n = q.size();
  Fusion f;
  f.scale_valid.assign(n, false);
  f.qn.assign(n, HeadingArray{});
  f.variation.assign(n, 0.0);
  f.alpha.assign(n, 0.0);
  double total_variation = 0.0;
  for (std::size_t s = 0; s < n; ++s) {
    if (!allowed.empty() && !allowed[s]) continue;
    const double peak = *std::max_element(q[s].begin(), q[s].end());
    if (!(peak >= p.validity_threshold)) continue;
    f.scale_valid[s] = true;
    for (int k = 0; k < kHeadings; ++k) f.qn[s][k] = q[s][k] / (peak + 1e-6);
    // ccw: headings 0, 1, ..., 7 in turn; as_coded: 0, 7, 6, ..., 1 (the code's clockwise order).
    auto at = [&](int i) { return p.variation_pairs == VariationPairs::ccw ? i : (kHeadings - i) % kHeadings; };
    for (int k = 0; k + 1 < kHeadings; ++k) f.variation[s] += std::abs(f.qn[s][at(k + 1)] - f.qn[s][at(k)]);
    total_variation += f.variation[s];
  }
  double best = -1.0;
  for (std::size_t s = 0; s < n; ++s) {
    if (!f.scale_valid[s]) continue;
    f.alpha[s] = f.variation[s] / (total_variation + 1e-6);
    for (int k = 0; k < kHeadings; ++k) f.fused[k] += f.alpha[s] * f.qn[s][k];
    if (f.alpha[s] > best) {
      best = f.alpha[s];
      f.dominant = static_cast<int>(s);
    }
  }
  double sx = 0.0, sy = 0.0;
  for (int k = 0; k < kHeadings; ++k) {
    sx += f.fused[k] * std::cos(basis_heading(k));
    sy += f.fused[k] * std::sin(basis_heading(k));
  }
  // A fused table of zeros (every valid scale flat, V = 0) names no heading: treat it
  // as no valid scale, so the agent explores instead of driving east by default.
  f.valid = f.dominant >= 0 && (sx != 0.0 || sy != 0.0);
  if (!f.valid) f.dominant = -1;
  f.heading = f.valid ? std::atan2(sy, sx) : 0.0;
  return f;
}

}  // namespace msnav::model
