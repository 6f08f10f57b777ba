#pragma once
// Validators for numeric options. CLI11's Range lets NaN through (every
// comparison with it is false) and an unsigned option takes "-1" as 2^64 - 1;
// these reject both with the option's name in the message.

#include <cmath>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace incline::cli {

/// A finite number in [lo, hi].
inline CLI::Validator finite_in(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  const std::string text = range.str();
  return CLI::Validator(
      [lo, hi, text](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v) || v < lo || v > hi) {
          return "must be a finite number in " + text + ", got '" + input + "'";
        }
        return {};
      },
      text);
}

/// A whole number in [lo, hi], checked before an unsigned option can wrap it.
inline CLI::Validator integer_in(double lo, double hi) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  const std::string text = range.str();
  return CLI::Validator(
      [lo, hi, text](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v) || v != std::floor(v) ||
            v < lo || v > hi) {
          return "must be a whole number in " + text + ", got '" + input + "'";
        }
        return {};
      },
      text);
}

/// Seeds: 0 .. 2^53 (exact in a double, and in every JSON reader).
inline CLI::Validator seed_check() { return integer_in(0.0, 9007199254740992.0); }

}  // namespace incline::cli
