#pragma once
// The model's state must stay finite: parameters within their ranges can still
// overflow it (r_w = 1e300), and a task then fails rather than computing on NaN.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "experiment/experiment_config.h"
#include "model/agent.h"

namespace msnav {

struct NonFiniteState : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws NonFiniteState unless every scale's place-cell potentials and rates and
// its reward weights are finite: a cheap test (3 n floats a scale) of a state
// that, once NaN, stays NaN.
void check_finite(const model::Agent& agent, std::int64_t steps);

// "variant NAME; parameters not at their defaults: r_w=1e300, ..." (the global ones).
std::string variant_parameters(const Variant& variant);

// Runs a task's work; a NonFiniteState comes out of it with the variant and its
// parameters named after what went wrong (a row's error keeps 255 characters).
template <typename Work>
auto naming_variant(const Variant& variant, Work&& work) {
  try {
    return work();
  } catch (const NonFiniteState& e) {
    throw NonFiniteState(std::string(e.what()) + " (" + variant_parameters(variant) + ")");
  }
}

}  // namespace msnav
