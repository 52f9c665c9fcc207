#include "model/head_direction.h"

#include <cmath>

#include "common/angles.h"

namespace msnav::model {

double basis_heading(int k) { return k * kTwoPi / kHeadings; }

HeadingArray head_direction_rates(const ModelParams& p, double heading, double speed) {
  HeadingArray v{};
  const double gain = p.hd_rate == HdRate::velocity ? speed : 1.0;
  for (int k = 0; k < kHeadings; ++k) v[k] = gain * std::cos(heading - basis_heading(k));
  return v;
}

}  // namespace msnav::model
