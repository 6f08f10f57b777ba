#pragma once
// Validators for numeric options. CLI11's Range lets NaN through (every
// comparison with it is false) and an unsigned option takes "-1" as 2^64 - 1;
// these reject both with the option's name in the message.

#include <cmath>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

namespace incline::cli {

/// A finite number in [lo, hi]; with `whole`, a whole number.
inline CLI::Validator number_in(double lo, double hi, bool whole) {
  std::ostringstream range;
  range << "[" << lo << ", " << hi << "]";
  const std::string what =
      std::string(whole ? "a whole number" : "a finite number") + " in " + range.str();
  return CLI::Validator(
      [lo, hi, whole, what](std::string& input) -> std::string {
        double v = 0.0;
        if (!CLI::detail::lexical_cast(input, v) || !std::isfinite(v) ||
            (whole && v != std::floor(v)) || v < lo || v > hi) {
          return "must be " + what + ", got '" + input + "'";
        }
        return {};
      },
      range.str());
}

inline CLI::Validator finite_in(double lo, double hi) { return number_in(lo, hi, false); }
/// Checked before an unsigned option can wrap a negative number.
inline CLI::Validator integer_in(double lo, double hi) { return number_in(lo, hi, true); }

/// Seeds: 0 .. 2^53 (exact in a double, and in every JSON reader).
inline CLI::Validator seed_check() { return integer_in(0.0, 9007199254740992.0); }

}  // namespace incline::cli
