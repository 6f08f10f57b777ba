#pragma once
/// \file
/// The report page: one self-contained HTML file (`incline evaluate|localize
/// --report DIR` writes DIR/report.html) that a person opens offline, with no
/// server: the trajectory over the map (zoom, pan, hover for time and error),
/// the error, quality, covariance and cost timelines (uPlot, vendored and
/// built in), the phase timings, the run's configuration and its summary
/// JSON.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "incline/core/localizer.hpp"
#include "incline/eval/evaluate.hpp"
#include "incline/mapping/map.hpp"

namespace incline::eval {

/// Writes `dir`/report.html (the folder is created). `summary` is the JSON
/// the command writes; `outcome` its replay and metrics; `run` gives the
/// truth; the map's grid is drawn under the paths (cut to at most
/// `max_cells` a side by keeping every k-th cell). Throws
/// std::runtime_error naming the file when it cannot be written.
void write_report(const std::filesystem::path& dir, const std::string& title,
                  const nlohmann::json& summary, const Outcome& outcome, const Run& run,
                  const mapping::Map& map, const LocalizerParams& params, int max_cells = 1000);

}  // namespace incline::eval
