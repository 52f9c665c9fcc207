#pragma once
#include <charconv>
#include <cmath>
#include <string>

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

}  // namespace msnav
