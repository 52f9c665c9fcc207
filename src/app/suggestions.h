#pragma once
// "Did you mean run?": the closest subcommand or option to a mistyped word, for the
// errors CLI11 reports without one.
#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace msnav::app {

// The number of insertions, deletions, substitutions and swaps of neighbouring
// letters that turn `a` into `b` (optimal string alignment distance).
int edit_distance(const std::string& a, const std::string& b);

// The name in `names` closest to `word`, when it is close enough to be what the user
// meant: a prefix either way, or within a third of its length in edits (at least 1).
std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& names);

// After a failed parse: a one-line message naming the first word that is neither a
// subcommand nor an option where it was given, with the closest name or the list of
// names, or naming the subcommands when none was given; empty otherwise (the error
// is then CLI11's own).
std::string unknown_word_message(const CLI::App& app);

}  // namespace msnav::app
