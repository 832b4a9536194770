#pragma once
// The one check every number a user gives goes through, on the command line
// of every binary and in the scene files alike: a finite number (NaN and inf
// refused by name), an integer where a count is meant, inside a range that is
// true (no value inside it may hang or blow up the run). The message names
// the flag or key, the value and the allowed range.
#include <fmt/format.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

#include "errors.hpp"

namespace mixstress {

struct NumberRule {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool integer = false;  // a count, a seed, an index
  bool lo_open = false;  // lo itself is not allowed (e.g. a speed > 0)
  std::string unit;      // "-" or "" for none

  // "[0, 2000] rev/min", "(0, 2000] rev/min", "an integer in [1, 400]".
  std::string describe() const { return (integer ? "an integer in " : "") + interval(); }
  std::string interval() const {
    const std::string u = unit.empty() || unit == "-" ? "" : " " + unit;
    if (std::isinf(lo) && std::isinf(hi)) return "any finite value" + u;
    const std::string lo_s = std::isinf(lo) ? "-inf" : fmt::format("{:g}", lo), hi_s = std::isinf(hi) ? "inf" : fmt::format("{:g}", hi);
    return fmt::format("{}{}, {}]{}", lo_open ? "(" : "[", lo_s, hi_s, u);
  }
  // Why v is not allowed, or "" if it is; `text`, if given, is how the
  // user wrote it ("NaN", "1e999").
  std::string violation(double v, const std::string& text = {}) const {
    const std::string shown = text.empty() ? fmt::format("{}", v) : text;
    const std::string u = unit.empty() || unit == "-" ? "" : " " + unit;
    if (std::isnan(v)) return fmt::format("{} is not a number; allowed: {}", shown, describe());
    if (std::isinf(v)) return fmt::format("{} is not finite; allowed: {}", shown, describe());
    if (v < lo || v > hi || (lo_open && v == lo))
      return fmt::format("{}{} is out of range {}{}", text.empty() ? fmt::format("{:g}", v) : text, u, interval(),
                         integer ? " (an integer)" : "");
    if (integer && v != std::floor(v))
      return fmt::format("{} is not an integer; allowed: {}", text.empty() ? fmt::format("{:g}", v) : text, describe());
    return {};
  }
};

// The whole string as a number, or nothing ("fast", "1.5x", "" are not).
inline std::optional<double> parse_number(const std::string& s) {
  // Only the decimal forms: strtod would also take leading blanks and hex ("0x10").
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0])) || s.find_first_of("xX") != std::string::npos) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return v;  // out-of-range literals come back as +-inf, refused as not finite
}

// Why the text given for `name` is not allowed ("" if it is).
inline std::string number_text_violation(const std::string& text, const NumberRule& rule) {
  const auto v = parse_number(text);
  if (!v) return fmt::format("'{}' is not a number; allowed: {}", text, rule.describe());
  return rule.violation(*v, text);
}

// Throws UsageError (command line) naming `name` when v is not allowed.
inline void check_number(const std::string& name, double v, const NumberRule& rule) {
  if (const std::string why = rule.violation(v); !why.empty()) throw UsageError(name + " = " + why);
}

}  // namespace mixstress
