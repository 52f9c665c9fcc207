#include "experiment/results_units.h"

#include <map>
#include <string>
#include <vector>

namespace msnav {

namespace {

struct Meaning {
  const char* units;  // "" for names; "1" for dimensionless numbers; per column for a table
  const char* description;
};

// The /trials fields (format versions 1 and 2; exploring_steps is newer and optional), as docs/results-format.md has them.
const std::map<std::string, Meaning>& trial_fields() {
  static const std::map<std::string, Meaning> fields = {
      {"experiment", {"", "experiment name"}},
      {"variant", {"", "variant name, one of the root attribute variant_names"}},
      {"root_seed", {"", "the root seed this row ran under, one of the root attribute root_seeds"}},
      {"world", {"", "world name (the world file's name)"}},
      {"strategy", {"", "strategy name"}},
      {"run", {"1", "run number (always 0 for path efficiency)"}},
      {"index", {"1", "trial number (path efficiency) or episode number (policy learning)"}},
      {"attempt", {"1", "attempt of this trial, 0 for the first (a timed-out trial may be replaced by a fresh attempt)"}},
      {"replaced", {"boolean (0 or 1)", "1 for a timed-out attempt that a later attempt of the same trial superseded"}},
      {"seed", {"", "the task's seed"}},
      {"steps", {"steps", "counted steps until the goal or the time limit (0 if failed)"}},
      {"reached_goal", {"boolean (0 or 1)", "1 if the goal was reached"}},
      {"timed_out", {"boolean (0 or 1)", "1 if the time limit ended it"}},
      {"sim_time_s", {"s", "simulated seconds, turns included"}},
      {"wall_time_s", {"s", "wall-clock seconds spent on it"}},
      {"failed", {"boolean (0 or 1)", "1 if the task failed with an error"}},
      {"error", {"", "the error message, empty unless failed"}},
      {"exploring_steps", {"steps", "counted steps taken exploring (no scale leading: dominant_scale -1); absent "
                                    "in files written before it was recorded"}},
  };
  return fields;
}

// Every other dataset, by its name (the last path component).
const std::map<std::string, Meaning>& datasets() {
  static const std::map<std::string, Meaning> names = {
      {"trials", {"see field_units", "one row per trial (path efficiency) or episode (policy learning); "
                                     "field_units and field_descriptions give each field's, in field order"}},
      {"trajectory", {"m, m, rad", "N x 3: x, y and heading (counterclockwise from +x) after each counted step; "
                                   "the start pose is /worlds/<world>/start"}},
      {"dominant_scale", {"1", "N: index into the root attribute scale_names of the scale that dominated "
                               "each step's decision; -1 while exploring"}},
      {"decisions", {"step, 1, rad, 1, 1, then 1", "D x (5 + 16 S): per decision the 0-based index of the counted "
                                                "step its command drives, its outcome (0 drive, 1 no valid scale, 2 "
                                                "loop), its heading (NaN unless a scale was valid), its dominant "
                                                "scale (index into scale_names, -1 none), the scale the cooldown "
                                                "left out of it (index into scale_names, -1 none; files of older "
                                                "builds lack this column: D x (4 + 16 S)); then for each of the "
                                                "strategy's S scales, in its order, the masked Q value of each "
                                                "basis heading k x 45 deg; then for each scale the sum of each "
                                                "heading's preplayed place-cell rates"}},
      {"x", {"m", "nx: grid x coordinates (cell centres)"}},
      {"y", {"m", "ny: grid y coordinates (cell centres)"}},
      {"place_rates", {"1", "n_cells x ny x nx: each place cell's settled rate (dimensionless) with the robot "
                            "held at each grid point; NaN inside an obstacle"}},
      {"reward", {"1", "ny x nx: the scale's reward-cell rate (dimensionless) at each grid point; NaN inside "
                       "an obstacle"}},
      {"arena_size", {"m", "2: size x, size y of the arena, centred on the origin"}},
      {"walls", {"m, m, m, m, rad", "K x 5: centre x, centre y, length, thickness and yaw of each obstacle wall"}},
      {"start", {"m, m, rad", "3: x, y and heading of the start pose"}},
      {"goal", {"m, m, m", "3: x, y and radius of the goal"}},
  };
  return names;
}

void write_if_absent(const h5::File& f, hid_t obj, const std::string& path, const std::string& name,
                     const std::string& value) {
  if (!h5::has_attr(f, path, name)) h5::write_attr(f, obj, name, value);
}

}  // namespace

void describe_results(const h5::File& f) {
  for (const std::string& path : h5::dataset_paths(f)) {
    const auto it = datasets().find(path.substr(path.rfind('/') + 1));
    if (it == datasets().end()) continue;
    h5::Handle ds = h5::open_dataset(f, path);
    write_if_absent(f, ds, path, "units", it->second.units);
    write_if_absent(f, ds, path, "description", it->second.description);
    if (path != "/trials" || h5::has_attr(f, path, "field_units")) continue;
    std::vector<std::string> units, descriptions;
    for (const std::string& field : h5::field_names(f, path)) {
      const auto m = trial_fields().find(field);
      units.emplace_back(m == trial_fields().end() ? "" : m->second.units);
      descriptions.emplace_back(m == trial_fields().end() ? "not described" : m->second.description);
    }
    h5::write_attr(f, ds, "field_units", units);
    h5::write_attr(f, ds, "field_descriptions", descriptions);
  }
}

}  // namespace msnav
