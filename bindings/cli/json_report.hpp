#pragma once
// Writing the CLI's machine-readable reports.

#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace incline::cli {

/// Writes `report` to `path` (nothing when `path` is empty); says so on stderr.
inline void write_json(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return;
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << report.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": write failed");
  std::cerr << "wrote " << path << "\n";
}

}  // namespace incline::cli
