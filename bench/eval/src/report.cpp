#include "incline/eval/report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "incline/mapping/localizer_config.hpp"

namespace incline::eval {

namespace report_assets {
// Built from bench/eval/report/ by cmake/EmbedAssets.cmake.
std::string uplot_js();
std::string uplot_css();
std::string report_js();
std::string report_css();
}  // namespace report_assets

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(const std::vector<unsigned char>& bytes) {
  static constexpr char kTable[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t a = bytes[i];
    const std::uint32_t b = i + 1 < bytes.size() ? bytes[i + 1] : 0U;
    const std::uint32_t c = i + 2 < bytes.size() ? bytes[i + 2] : 0U;
    const std::uint32_t v = (a << 16U) | (b << 8U) | c;
    out += kTable[(v >> 18U) & 63U];
    out += kTable[(v >> 12U) & 63U];
    out += i + 1 < bytes.size() ? kTable[(v >> 6U) & 63U] : '=';
    out += i + 2 < bytes.size() ? kTable[v & 63U] : '=';
  }
  return out;
}

/// The grid, every k-th cell, one byte a cell: 0 unknown, 1 occupied,
/// 2..255 traversable by elevation (its range over the known cells).
json grid_json(const mapping::ElevationGrid& grid, int max_cells) {
  const mapping::GridGeometry& g = grid.geometry;
  if (g.width <= 0 || g.height <= 0) return nullptr;
  const int k = std::max(1, (std::max(g.width, g.height) + max_cells - 1) / max_cells);
  const int w = (g.width + k - 1) / k;
  const int h = (g.height + k - 1) / k;
  float lo = std::numeric_limits<float>::infinity();
  float hi = -lo;
  for (std::size_t i = 0; i < g.cells(); ++i) {
    if (grid.traversable(i)) {
      lo = std::min(lo, grid.elevation_m[i]);
      hi = std::max(hi, grid.elevation_m[i]);
    }
  }
  std::vector<unsigned char> cells(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const std::size_t i = grid.index(c * k, r * k);
      unsigned char v = 0;
      if (grid.occupancy[i] >= 50) {
        v = 1;
      } else if (grid.traversable(i)) {
        const float s = hi > lo ? (grid.elevation_m[i] - lo) / (hi - lo) : 0.5F;
        v = static_cast<unsigned char>(2 + std::lround(253.0F * std::clamp(s, 0.0F, 1.0F)));
      }
      cells[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) +
            static_cast<std::size_t>(c)] = v;
    }
  }
  // The page draws cell (c, r) as a square of side `cell` from the origin;
  // a rotated grid (origin yaw) is drawn unrotated.
  return {{"width", w},
          {"height", h},
          {"cell", g.resolution_m * k},
          {"origin_x", g.origin_x_m},
          {"origin_y", g.origin_y_m},
          {"elevation_min", std::isfinite(lo) ? json(lo) : json()},
          {"elevation_max", std::isfinite(hi) ? json(hi) : json()},
          {"cells", base64(cells)}};
}

/// Every `stride`-th element, so that a long run's page stays light.
template <class T, class F>
json column(const std::vector<T>& v, std::size_t stride, F&& get) {
  json out = json::array();
  for (std::size_t i = 0; i < v.size(); i += stride) out.push_back(get(v[i]));
  return out;
}

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << std::fixed << v;
  return s.str();
}

std::string html_escape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '<') {
      out += "&lt;";
    } else if (c == '>') {
      out += "&gt;";
    } else if (c == '&') {
      out += "&amp;";
    } else {
      out += c;
    }
  }
  return out;
}

/// JSON inside a <script>: "</" would end the element.
std::string script_json(const json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<' && i + 1 < s.size() && s[i + 1] == '/') {
      out += "<\\/";
      ++i;
    } else {
      out += s[i];
    }
  }
  return out;
}

}  // namespace

void write_report(const fs::path& dir, const std::string& title, const json& summary,
                  const Outcome& outcome, const Run& run, const mapping::Map& map,
                  const LocalizerParams& params, int max_cells) {
  const Replay& replay = outcome.replay;
  constexpr std::size_t kMaxPoints = 20000;
  const std::size_t step_stride = std::max<std::size_t>(1, replay.steps.size() / kMaxPoints + 1);
  json estimate{
      {"t", column(replay.steps, step_stride, [](const Step& s) { return s.stamp_s; })},
      {"x", column(replay.steps, step_stride, [](const Step& s) { return s.pose.x(); })},
      {"y", column(replay.steps, step_stride, [](const Step& s) { return s.pose.y(); })},
      {"quality", column(replay.steps, step_stride, [](const Step& s) { return s.quality; })},
      {"trace",
       column(replay.steps, step_stride, [](const Step& s) { return s.covariance_trace; })},
      {"particles", column(replay.steps, step_stride, [](const Step& s) { return s.particles; })},
      {"correct_ms",
       column(replay.steps, step_stride, [](const Step& s) { return s.correct_ms; })}};
  json truth = nullptr;
  if (!run.ground_truth.empty()) {
    const std::size_t stride = std::max<std::size_t>(1, run.ground_truth.size() / kMaxPoints + 1);
    truth = {
        {"x", column(run.ground_truth, stride, [](const StampedPose& p) { return p.pose.x(); })},
        {"y", column(run.ground_truth, stride, [](const StampedPose& p) { return p.pose.y(); })}};
  }
  json errors = nullptr;
  if (outcome.scored) {
    const std::vector<StepError>& e = outcome.metrics.errors;
    const std::size_t stride = std::max<std::size_t>(1, e.size() / kMaxPoints + 1);
    errors = {
        {"t", column(e, stride, [](const StepError& s) { return s.stamp_s; })},
        {"translation", column(e, stride, [](const StepError& s) { return s.translation_3d_m; })},
        {"yaw", column(e, stride, [](const StepError& s) { return s.yaw_rad; })}};
  }
  json facts = json::array();
  const auto fact = [&facts](const std::string& k, const std::string& v) {
    facts.push_back({k, v});
  };
  fact("run", summary.value("run", summary.value("world", std::string("-"))));
  fact("map", summary.value("map", std::string("-")));
  fact("backend", summary.value("backend", std::string("-")));
  fact("data",
       fixed(replay.duration_s, 1) + " s, " + std::to_string(replay.steps.size()) + " corrections");
  if (outcome.scored) {
    const Metrics& m = outcome.metrics;
    fact("translation error (3D)", "mean " + fixed(m.translation_3d.mean, 3) + " m, max " +
                                       fixed(m.translation_3d.max, 3) + " m (" +
                                       std::to_string(m.samples) + " estimates)");
    fact("yaw error", "mean " + fixed(m.yaw.mean, 4) + " rad, max " + fixed(m.yaw.max, 4) + " rad");
  } else {
    fact("ground truth", "none: no error to score");
  }
  fact("recoveries", std::to_string(replay.recoveries_s.size()) + " adopted of " +
                         std::to_string(replay.recovery_searches) + " searches");
  json phases = json::array();
  const auto phase = [&phases](const std::string& k, const std::string& v) {
    phases.push_back({k, v});
  };
  const auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (const double x : v) s += x;
    return v.empty() ? 0.0 : s / static_cast<double>(v.size());
  };
  phase("replay wall time",
        fixed(replay.wall_s, 2) + " s (real-time factor " +
            fixed(replay.wall_s > 0 ? replay.duration_s / replay.wall_s : 0.0, 1) + ")");
  phase("caster set-up", fixed(outcome.caster_setup_s, 2) + " s");
  phase("correction", fixed(mean(replay.correct_ms), 2) + " ms mean over " +
                          std::to_string(replay.correct_ms.size()));
  phase("prediction", fixed(mean(replay.predict_ms), 3) + " ms mean over " +
                          std::to_string(replay.predict_ms.size()));
  phase("reseed", fixed(mean(replay.reseed_ms), 3) + " ms mean over " +
                      std::to_string(replay.reseed_ms.size()));
  if (!replay.recover_ms.empty()) {
    phase("recovery / global search", fixed(mean(replay.recover_ms), 1) + " ms mean over " +
                                          std::to_string(replay.recover_ms.size()));
  }
  const json data{{"title", title},
                  {"facts", facts},
                  {"phases", phases},
                  {"estimate", estimate},
                  {"truth", truth},
                  {"errors", errors},
                  {"grid", grid_json(map.grid, std::max(16, max_cells))},
                  {"thresholds",
                   {{"low", params.reseed.low_quality_threshold},
                    {"good", params.reseed.good_quality_threshold}}},
                  {"config", mapping::localizer_params_yaml(params)},
                  {"summary", summary}};

  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  const fs::path path = dir / "report.html";
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
      << html_escape(title) << "</title>\n<style>" << report_assets::uplot_css() << "\n"
      << report_assets::report_css() << "</style>\n<script>" << report_assets::uplot_js()
      << "</script>\n</head><body>\n<h1>" << html_escape(title) << "</h1>\n"
      << "<p class=\"sub\">incline " << INCLINE_VERSION << " report: one file, works offline.</p>\n"
      << "<table class=\"facts\" id=\"facts\"></table>\n"
      << "<h2>Trajectory over the map</h2>\n<p class=\"legend\"><span><i style=\"background:"
         "#d7301f\"></i>estimate</span><span id=\"legend-truth\"><i "
         "style=\"background:#1a9850\"></i>truth</span>"
         "<span>wheel: zoom, drag: pan, hover: time and error</span></p>\n"
      << "<div id=\"view\"><canvas id=\"trajectory\" width=\"1100\" height=\"700\"></canvas>"
         "<div id=\"tip\"></div></div>\n"
      << "<h2>Timelines</h2>\n<div id=\"chart-error\"></div>\n<div id=\"chart-quality\"></div>\n"
      << "<div id=\"chart-trace\"></div>\n<div id=\"chart-cost\"></div>\n"
      << "<h2>Phase timings</h2>\n<table class=\"facts\" id=\"phases\"></table>\n"
      << "<h2>Configuration</h2>\n<pre id=\"config\"></pre>\n"
      << "<h2>Summary JSON</h2>\n<pre id=\"summary-json\"></pre>\n"
      << "<script>window.INCLINE = " << script_json(data) << ";</script>\n"
      << "<script>" << report_assets::report_js() << "</script>\n</body></html>\n";
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

}  // namespace incline::eval
