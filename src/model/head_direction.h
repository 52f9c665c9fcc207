#pragma once
// Head-direction cells: 8 cells with preferred directions theta_k = 45 deg * k
// (the basis headings). Rates may be negative; they are not rectified.
#include <array>

#include "model/params.h"

namespace msnav::model {

constexpr int kHeadings = 8;
using HeadingArray = std::array<double, kHeadings>;

double basis_heading(int k);
// cos(theta - theta_k), times the speed (m/s) for the `velocity` variant.
HeadingArray head_direction_rates(const ModelParams& p, double heading, double speed);

}  // namespace msnav::model
