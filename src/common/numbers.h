#pragma once
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>

namespace msnav {

// The shortest text that reads back as exactly `v` (0.3, not 0.29999999999999999):
// plain digits from 1e-4 to 1e16, as Python's repr writes them, and outside that an
// exponent with a point in the mantissa (1.0e-06), which YAML 1.1 readers such as
// PyYAML also take for a number.
inline std::string shortest(double v) {
  char buf[64];
  const double a = std::abs(v);
  if (a == 0.0 || (a >= 1e-4 && a < 1e16)) return {buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed).ptr};
  std::string text(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific).ptr);
  const auto e = text.find('e');
  if (e != std::string::npos && text.find('.') == std::string::npos) text.insert(e, ".0");
  return text;
}

// The one syntax of numbers in every input (files, --set, the command line): plain
// decimal. An integer is an optional '-' and "0" or digits not starting with 0: no
// '+', spaces, leading zeros (YAML 1.1 reads 010 as octal 8), hex or digit
// separators. Returns nothing for anything else and for values beyond long long.
inline std::optional<long long> parse_decimal_integer(std::string_view text) {
  const std::string_view digits = text.substr(!text.empty() && text[0] == '-' ? 1 : 0);
  if (digits.empty() || (digits[0] == '0' && digits.size() > 1)) return std::nullopt;
  for (char ch : digits)
    if (ch < '0' || ch > '9') return std::nullopt;
  long long v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

// An integer as above within lo..hi.
inline std::optional<long long> parse_decimal_integer(std::string_view text, long long lo, long long hi) {
  const auto v = parse_decimal_integer(text);
  if (!v || *v < lo || *v > hi) return std::nullopt;
  return v;
}

// What a refused integer is told: "expected a decimal integer in 1..1000000".
inline std::string integer_expectation(long long lo, long long hi) {
  return "expected a decimal integer in " + std::to_string(lo) + ".." + std::to_string(hi);
}

// A finite decimal number: an optional '-', an integer part as above (or none
// before a point), an optional fraction, an optional exponent (1e-3, 2.5E+4). No
// nan, inf, hex floats, '+' or spaces; nothing when it overflows (1e999) or
// underflows to zero or a denormal (1e-999).
inline std::optional<double> parse_decimal_number(std::string_view text) {
  std::size_t i = !text.empty() && text[0] == '-' ? 1 : 0;
  const std::size_t int_start = i;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
  const std::size_t int_digits = i - int_start;
  if (int_digits > 1 && text[int_start] == '0') return std::nullopt;
  std::size_t frac_digits = 0;
  if (i < text.size() && text[i] == '.') {
    ++i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i, ++frac_digits;
  }
  if (int_digits + frac_digits == 0) return std::nullopt;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    if (i < text.size() && (text[i] == '-' || text[i] == '+')) ++i;
    const std::size_t exp_start = i;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9') ++i;
    if (i == exp_start) return std::nullopt;
  }
  if (i != text.size()) return std::nullopt;
  double v = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) return std::nullopt;
  if (v != 0 && std::abs(v) < 2.2250738585072014e-308) return std::nullopt;
  if (v == 0) {
    for (char ch : text.substr(0, text.find_first_of("eE")))
      if (ch >= '1' && ch <= '9') return std::nullopt;  // 1e-999 read as 0
  }
  return v;
}

}  // namespace msnav
