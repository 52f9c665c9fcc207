#pragma once
// Boundary vector cells of one scale: 8 directions x `bvc_distances` preferred
// distances, each rate a sum over beams of two normalised Gaussians (docs/model.md).
// Cell index = direction * bvc_distances + distance index.
//
// Only beams within kAngularCutoff sigma_theta of a cell's direction, and only
// distances within kRadialCutoff sigma_r of a beam's range, are summed: the terms
// left out are below exp(-32) of the peak, under float precision. The radial
// Gaussians are evaluated kBlock distances at a time, as vector exponentials.
#include <Eigen/Core>
#include <span>
#include <vector>

#include "model/params.h"

namespace msnav::model {

constexpr double kAngularCutoff = 8.0;
constexpr double kRadialCutoff = 8.0;
constexpr int kBlock = 16;

double normal_pdf(double x, double sigma);

class BoundaryVectorCells {
 public:
  BoundaryVectorCells(const ModelParams& p, int beams);

  int size() const { return directions_ * distances_; }
  int distances() const { return distances_; }
  double preferred_distance(int m) const { return m * spacing_; }
  double preferred_direction(int k) const;

  // Rates for an allocentric scan (ranges[j] at angle 2*pi*j/beams).
  void rates(std::span<const double> ranges, Eigen::VectorXf& out) const;

 private:
  struct Tap {
    int beam;
    float weight;  // angular Gaussian times radial normalisation, over N_bvc
  };
  int directions_;
  int distances_;
  int padded_;  // distances rounded up to whole blocks
  int beams_;
  double spacing_;
  double sigma_r_;
  std::vector<std::vector<Tap>> taps_;  // per direction
};

}  // namespace msnav::model
