#include "app/suggestions.h"

#include <algorithm>
#include <tuple>

namespace msnav::app {

int edit_distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

namespace {

std::string bare(const std::string& name) {
  const auto start = name.find_first_not_of('-');
  return start == std::string::npos ? "" : name.substr(start);
}

bool is_prefix(const std::string& a, const std::string& b) {
  return a.size() >= 2 && a.size() <= b.size() && b.compare(0, a.size(), a) == 0;
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::vector<std::string> subcommand_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (!sub->get_name().empty()) names.push_back(sub->get_name());
  return names;
}

std::vector<std::string> option_names(const CLI::App& app) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options()) {
    for (const auto& l : opt->get_lnames()) names.push_back("--" + l);
    for (const auto& s : opt->get_snames()) names.push_back("-" + s);
  }
  return names;
}

}  // namespace

std::optional<std::string> closest(const std::string& word, const std::vector<std::string>& names) {
  const std::string w = bare(word);
  std::optional<std::string> best;
  std::tuple<int, int> best_score{2, 0};  // (not a prefix, distance): smaller is closer
  for (const auto& name : names) {
    const std::string n = bare(name);
    const int d = edit_distance(w, n);
    const bool prefix = is_prefix(w, n) || is_prefix(n, w);
    if (!prefix && d > std::max<int>(1, static_cast<int>(n.size()) / 3)) continue;
    const std::tuple<int, int> score{prefix ? 0 : 1, d};
    if (score < best_score) {
      best_score = score;
      best = name;
    }
  }
  return best;
}

std::string unknown_word_message(const CLI::App& root) {
  // The chain of chosen subcommands: msnav, then e.g. world, check.
  std::vector<const CLI::App*> chain{&root};
  while (!chain.back()->get_subcommands().empty()) chain.push_back(chain.back()->get_subcommands().front());
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const CLI::App& app = **it;
    std::string where = "msnav";
    for (auto up = chain.begin(); *up != &app; ++up) where += " " + (*(up + 1))->get_name();
    for (const std::string& word : app.remaining()) {
      if (word.empty() || word == "--") continue;
      const bool option = word[0] == '-';
      const std::vector<std::string> names = option ? option_names(app) : subcommand_names(app);
      if (names.empty()) continue;  // an extra positional argument: CLI11 says so
      const std::string given = option ? word.substr(0, word.find('=')) : word;
      const std::string kind = option ? "option" : "command";
      std::string message = where + ": error: unknown " + kind + " '" + given + "'";
      if (const auto guess = closest(given, names)) return message + "; did you mean '" + *guess + "'?";
      return message + " (the " + kind + "s" + (option ? " of " + where : "") + ": " + join(names) + ")";
    }
  }
  // No subcommand where one is needed: say which there are.
  const CLI::App& last = *chain.back();
  if (last.get_require_subcommand_min() > 0 && !subcommand_names(last).empty()) {
    std::string where = "msnav";
    for (std::size_t i = 1; i < chain.size(); ++i) where += " " + chain[i]->get_name();
    return where + ": error: a command is needed (the commands: " + join(subcommand_names(last)) + ")";
  }
  return "";
}

}  // namespace msnav::app
