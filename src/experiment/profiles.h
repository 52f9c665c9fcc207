#pragma once
// Named profiles: sets of overrides an experiment or a variant applies by name
// (`profile: authors_code`). docs/experiments.md lists each override and its source.
#include <string>
#include <vector>

namespace msnav {

struct Profile {
  std::string name;
  std::string description;
  std::vector<std::string> overrides;  // "key=value", as for --set
};

const std::vector<Profile>& profiles();
// The profile of that name, or null.
const Profile* find_profile(const std::string& name);

}  // namespace msnav
