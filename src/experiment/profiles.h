#pragma once
// Named profiles: sets of overrides an experiment or a variant applies by name
// (`profile: authors_code`). A profile is a list of choices, each one or more
// overrides that belong together (a square goal and its half-width); a study
// toggles a choice as a whole. docs/experiments.md lists each choice and its source.
#include <string>
#include <vector>

namespace msnav {

struct ProfileChoice {
  std::string name;
  std::vector<std::string> overrides;  // "key=value", as for --set
};

struct Profile {
  std::string name;
  std::string description;
  std::vector<ProfileChoice> choices;

  std::vector<std::string> overrides() const;  // every choice's, in order
};

const std::vector<Profile>& profiles();
// The profile of that name, or null.
const Profile* find_profile(const std::string& name);
// Every profile, or one, as YAML: {name: {description, choices: {choice: {key: value}}}}.
std::string profiles_yaml(const std::string& only = "");

}  // namespace msnav
