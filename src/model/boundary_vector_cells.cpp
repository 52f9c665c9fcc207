#include "model/boundary_vector_cells.h"

#include <algorithm>
#include <cmath>

#include "common/angles.h"
#include "model/head_direction.h"

namespace msnav::model {

double normal_pdf(double x, double sigma) {
  return std::exp(-x * x / (2.0 * sigma * sigma)) / (std::sqrt(kTwoPi) * sigma);
}

BoundaryVectorCells::BoundaryVectorCells(const ModelParams& p, int beams)
    : directions_(kHeadings),
      distances_(p.bvc_distances),
      beams_(beams),
      spacing_(p.bvc_max_distance / (p.bvc_distances - 1)),
      sigma_r_(p.sigma_r),
      taps_(kHeadings) {
  const double sigma_theta = deg_to_rad(p.sigma_theta_deg);
  const double n_bvc = static_cast<double>(size());
  for (int k = 0; k < directions_; ++k) {
    for (int j = 0; j < beams_; ++j) {
      const double da = wrap_angle(kTwoPi * j / beams_ - preferred_direction(k));
      if (std::abs(da) <= kAngularCutoff * sigma_theta) taps_[k].push_back({j, normal_pdf(da, sigma_theta) / n_bvc});
    }
  }
}

double BoundaryVectorCells::preferred_direction(int k) const { return basis_heading(k); }

void BoundaryVectorCells::rates(std::span<const double> ranges, Eigen::VectorXf& out) const {
  out.setZero(size());
  const double inv2s2 = 1.0 / (2.0 * sigma_r_ * sigma_r_);
  const double norm = 1.0 / (std::sqrt(kTwoPi) * sigma_r_);
  // Along the uniform distance grid, successive Gaussian values differ by a ratio
  // that itself changes by a constant factor: two multiplications per term.
  const double step_decay = std::exp(-spacing_ * spacing_ / (sigma_r_ * sigma_r_));
  const double reach = kRadialCutoff * sigma_r_;
  for (int k = 0; k < directions_; ++k) {
    float* acc = out.data() + k * distances_;
    for (const Tap& tap : taps_[k]) {
      const double r = ranges[tap.beam];
      const int lo = std::max(0, static_cast<int>(std::ceil((r - reach) / spacing_)));
      const int hi = std::min(distances_ - 1, static_cast<int>(std::floor((r + reach) / spacing_)));
      if (lo > hi) continue;
      const int m0 = std::clamp(static_cast<int>(std::lround(r / spacing_)), lo, hi);
      const double x0 = m0 * spacing_ - r;
      const double g0 = tap.weight * norm * std::exp(-x0 * x0 * inv2s2);
      acc[m0] += static_cast<float>(g0);
      // Upwards: g(m+1)/g(m) = exp(-(2 x_m s + s^2) / (2 sigma^2)).
      double g = g0, ratio = std::exp(-(2.0 * x0 * spacing_ + spacing_ * spacing_) * inv2s2);
      for (int m = m0 + 1; m <= hi; ++m) {
        g *= ratio;
        ratio *= step_decay;
        acc[m] += static_cast<float>(g);
      }
      g = g0;
      ratio = std::exp(-(-2.0 * x0 * spacing_ + spacing_ * spacing_) * inv2s2);
      for (int m = m0 - 1; m >= lo; --m) {
        g *= ratio;
        ratio *= step_decay;
        acc[m] += static_cast<float>(g);
      }
    }
  }
}

}  // namespace msnav::model
