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
      padded_((p.bvc_distances + kBlock - 1) / kBlock * kBlock),
      beams_(beams),
      spacing_(p.bvc_max_distance / (p.bvc_distances - 1)),
      sigma_r_(p.sigma_r),
      taps_(kHeadings) {
  const double sigma_theta = deg_to_rad(p.sigma_theta_deg);
  const double n_bvc = static_cast<double>(size());
  const double radial_norm = 1.0 / (std::sqrt(kTwoPi) * sigma_r_);
  // as_coded: the code's BVCs take its scan index i (which runs clockwise from the
  // heading's opposite: our beam j is its i = (beams/2 - j) mod beams) to lie at
  // 2*pi*i/(beams - 1), spacing 2*pi/719 with the last beam back at 0.
  const bool as_coded = p.bvc_angle_grid == BvcAngleGrid::as_coded;
  auto beam_angle = [&](int j) {
    if (!as_coded) return kTwoPi * j / beams_;
    const int i = ((beams_ / 2 - j) % beams_ + beams_) % beams_;
    return kTwoPi * i / (beams_ - 1);
  };
  for (int k = 0; k < directions_; ++k) {
    for (int j = 0; j < beams_; ++j) {
      const double da = wrap_angle(beam_angle(j) - preferred_direction(k));
      if (std::abs(da) <= kAngularCutoff * sigma_theta)
        taps_[k].push_back({j, static_cast<float>(normal_pdf(da, sigma_theta) * radial_norm / n_bvc)});
    }
  }
}

double BoundaryVectorCells::preferred_direction(int k) const { return basis_heading(k); }

void BoundaryVectorCells::rates(std::span<const double> ranges, Eigen::VectorXf& out) const {
  using Block = Eigen::Array<float, kBlock, 1>;
  const Block lane = Block::LinSpaced(0.0f, static_cast<float>(kBlock - 1));
  const float spacing = static_cast<float>(spacing_);
  const float inv2s2 = static_cast<float>(1.0 / (2.0 * sigma_r_ * sigma_r_));
  // Subtracting the Gaussian's value at the cutoff makes every term beyond it exactly
  // zero (the shift, exp(-32) of a tap's peak, is below float precision).
  const float at_cutoff = static_cast<float>(std::exp(-0.5 * kRadialCutoff * kRadialCutoff));
  const double reach = kRadialCutoff * sigma_r_;
  thread_local Eigen::ArrayXf acc;  // per direction, distances padded to whole blocks
  acc.setZero(directions_ * padded_);
  for (int k = 0; k < directions_; ++k) {
    for (const Tap& tap : taps_[k]) {
      const double r = ranges[tap.beam];
      const int lo = std::max(0, static_cast<int>(std::ceil((r - reach) / spacing_)));
      const int hi = std::min(distances_ - 1, static_cast<int>(std::floor((r + reach) / spacing_)));
      for (int b = lo - lo % kBlock; b <= hi; b += kBlock) {
        const Block x = lane * spacing + static_cast<float>(b * spacing_ - r);  // error ~ |x| * 2^-23
        const Block arg = x.square() * inv2s2;
        acc.segment<kBlock>(k * padded_ + b) += tap.weight * ((-arg).exp() - at_cutoff).max(0.0f);
      }
    }
  }
  out.resize(size());
  for (int k = 0; k < directions_; ++k) out.segment(k * distances_, distances_) = acc.segment(k * padded_, distances_);
}

}  // namespace msnav::model
