#pragma once
// Action selection: the obstacle mask, per-scale validity, normalisation, the
// directional variation weights alpha, and their fusion into one heading (docs/model.md, Dynamic integration of scales).
#include <array>
#include <span>
#include <vector>

#include "model/head_direction.h"
#include "model/params.h"

namespace msnav::model {

using SafeMask = std::array<bool, kHeadings>;

// A heading is safe when the smallest range in the sector centred on it is >= d_safe.
SafeMask obstacle_mask(const ModelParams& p, std::span<const double> ranges);

struct Fusion {
  bool valid = false;             // some scale passed the validity threshold
  double heading = 0.0;           // the fused, continuous heading
  int dominant = -1;              // index (into q) of the valid scale with the largest alpha
  std::vector<bool> scale_valid;
  std::vector<HeadingArray> qn;   // normalised Q per scale (zero for invalid scales)
  std::vector<double> variation;  // V per scale
  std::vector<double> alpha;
  HeadingArray fused{};
};

// q[s][k]: scale s's Q for basis heading k, already masked. `allowed` (optional,
// same length as q) leaves scales out of the decision.
Fusion fuse(const ModelParams& p, const std::vector<HeadingArray>& q, const std::vector<bool>& allowed = {});

}  // namespace msnav::model
