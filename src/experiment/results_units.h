#pragma once
// Units and meanings of what a results file holds, carried by the file itself: a
// `units` and a `description` attribute on every dataset, and `field_units` and
// `field_descriptions` (string arrays in field order) on /trials, so that h5dump -A
// or h5py alone explain a file (docs/results-format.md).
#include "experiment/hdf5.h"

namespace msnav {

// Adds those attributes to every dataset of `f` that lacks them: writing a file and
// merging shards that already carry them call the same function.
void describe_results(const h5::File& f);

}  // namespace msnav
