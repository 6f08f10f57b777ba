#include "incline/eval/plots.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "figure.hpp"

namespace incline::eval {
namespace {

using figure::Colour;

/// One panel over time: the `lines` against `times`, y from 0 to the maxima.
struct Series {
  const std::vector<double>* times;
  std::vector<double> values;
  figure::LegendEntry legend;
};

void panel(cairo_t* cr, double left, double top, double width, double height,
           const std::vector<Series>& lines, double t0, double t1, const std::string& y_label,
           bool legend) {
  double vmax = 0.0;
  for (const Series& s : lines) {
    for (const double v : s.values) vmax = std::max(vmax, v);
  }
  figure::Axes a{left, top, width, height, t0, t1, 0.0, vmax > 0.0 ? vmax * 1.05 : 1.0};
  figure::draw_axes(cr, a, "time, s", y_label);
  std::vector<figure::LegendEntry> entries;
  for (const Series& s : lines) {
    figure::draw_line(cr, a, *s.times, s.values, s.legend.colour, s.legend.line_width_px);
    entries.push_back(s.legend);
  }
  if (legend) figure::draw_legend(cr, left + width - 170, top + 8, entries);
}

}  // namespace

void plot_trajectories(const mapping::ElevationGrid& grid, const std::vector<StampedPose>& truth,
                       const Replay& replay, const std::filesystem::path& png) {
  const mapping::GridGeometry& g = grid.geometry;
  const double side_m = std::max(g.width, g.height) * g.resolution_m;
  const double px_per_m = std::clamp(1000.0 / std::max(side_m, 1e-6), 0.5, 80.0);
  constexpr double kLeft = 78.0, kTop = 36.0, kBottom = 84.0, kPanel = 200.0;
  const figure::Axes axes = figure::grid_axes(g, kLeft, kTop, px_per_m);
  figure::Page page(static_cast<int>(std::ceil(kLeft + axes.width + kPanel)),
                    static_cast<int>(std::ceil(std::max(kTop + axes.height + kBottom, 420.0))));
  cairo_t* cr = page.cr();
  const auto [zmin, zmax] = figure::elevation_range(grid);
  const double span = std::max(1e-6, static_cast<double>(zmax - zmin));
  figure::draw_cells(cr, axes, grid, [&](std::size_t i) {
    if (grid.occupancy[i] >= 50) return figure::kBlack;
    if (!grid.traversable(i)) return figure::kGrey;
    // Paler, so that the trajectories stand out.
    const Colour v = figure::viridis((grid.elevation_m[i] - zmin) / span);
    return Colour{(v.r + 2) / 3, (v.g + 2) / 3, (v.b + 2) / 3};
  });
  // Map frame -> the axes' data frame (the grid's own frame when rotated).
  const bool rotated = g.origin_yaw_rad != 0.0;
  const auto path = [&](std::size_t n, const auto& at, std::vector<double>& xs,
                        std::vector<double>& ys) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d p = at(i);
      const Eigen::Vector2d q = rotated ? g.to_grid(p.x(), p.y()) : Eigen::Vector2d(p.x(), p.y());
      xs.push_back(q.x());
      ys.push_back(q.y());
    }
  };
  std::vector<double> tx, ty, ex, ey;
  path(
      truth.size(), [&](std::size_t i) { return truth[i].pose.translation(); }, tx, ty);
  path(
      replay.steps.size(), [&](std::size_t i) { return replay.steps[i].pose.translation(); }, ex,
      ey);
  const Colour white{1.0, 1.0, 1.0};
  figure::draw_line(cr, axes, tx, ty, white, 4.0);
  figure::draw_line(cr, axes, tx, ty, figure::kBlack, 1.5);
  figure::draw_line(cr, axes, ex, ey, figure::kRed, 1.5);
  figure::draw_axes(cr, axes, rotated ? "along the grid's rows, m" : "x, m",
                    rotated ? "along its columns, m" : "y, m");
  figure::text(cr, kLeft, kTop - 14, "trajectory over the map (north up)", 14.0);
  figure::draw_scale_bar(cr, kLeft, kTop + axes.height + 60, px_per_m, axes.width / 3);
  const double px = kLeft + axes.width + 24;
  figure::draw_legend(cr, px, kTop,
                      {{"ground truth", figure::kBlack, false, 1.5},
                       {"estimate", figure::kRed, false, 1.5},
                       {"obstacle", figure::kBlack, true},
                       {"unknown", figure::kGrey, true}});
  figure::draw_colour_bar(cr, px, kTop + 130, 22, 170, zmin, zmax, "elevation, m");
  page.save(png);
}

void plot_errors(const Metrics& metrics, const Replay& replay, const std::filesystem::path& png) {
  std::vector<double> t, tq;
  Series trans3{&t, {}, {"3D translation", figure::kRed}};
  Series trans2{&t, {}, {"2D translation", {0.95, 0.6, 0.1}, false, 1.5}};
  Series yaw{&t, {}, {"yaw", figure::kBlue}};
  Series quality{&tq, {}, {"quality", figure::kGreen}};
  for (const StepError& e : metrics.errors) {
    t.push_back(e.stamp_s);
    trans3.values.push_back(e.translation_3d_m);
    trans2.values.push_back(e.translation_2d_m);
    yaw.values.push_back(e.yaw_rad);
  }
  for (const Step& s : replay.steps) {
    tq.push_back(s.stamp_s);
    quality.values.push_back(s.quality);
  }
  double t0 = 0.0, t1 = 1.0;
  if (!tq.empty() || !t.empty()) {
    t0 = std::min(t.empty() ? tq.front() : t.front(), tq.empty() ? t.front() : tq.front());
    t1 = std::max(t.empty() ? tq.back() : t.back(), tq.empty() ? t.back() : tq.back());
    if (!(t1 > t0)) t1 = t0 + 1.0;
  }
  constexpr double kLeft = 84.0, kWidth = 900.0, kHeight = 170.0, kGap = 72.0, kTop = 40.0;
  figure::Page page(static_cast<int>(kLeft + kWidth + 30),
                    static_cast<int>(kTop + 3 * (kHeight + kGap)));
  cairo_t* cr = page.cr();
  figure::text(cr, kLeft, kTop - 16, "errors against ground truth, and the filter's quality", 14.0);
  panel(cr, kLeft, kTop, kWidth, kHeight, {trans3, trans2}, t0, t1, "translation error, m", true);
  panel(cr, kLeft, kTop + (kHeight + kGap), kWidth, kHeight, {yaw}, t0, t1, "yaw error, rad",
        false);
  panel(cr, kLeft, kTop + 2 * (kHeight + kGap), kWidth, kHeight, {quality}, t0, t1,
        "quality (Eq. 9)", false);
  page.save(png);
}

void plot_kidnaps(const Metrics& metrics, const Replay& replay,
                  const std::vector<KidnapOutcome>& kidnaps, const KidnapRules& rules,
                  const std::filesystem::path& png) {
  constexpr double kBefore_s = 5.0, kAfter_s = 20.0;
  constexpr double kLeft = 84.0, kWidth = 300.0, kHeight = 150.0, kGapX = 90.0, kGapY = 84.0;
  constexpr double kTop = 60.0;
  const std::size_t rows = std::max<std::size_t>(kidnaps.size(), 1);
  figure::Page page(static_cast<int>(kLeft + 3 * (kWidth + kGapX)),
                    static_cast<int>(kTop + static_cast<double>(rows) * (kHeight + kGapY)));
  cairo_t* cr = page.cr();
  figure::text(cr, kLeft, 24,
               "kidnaps: error, quality and covariance trace around each (vertical line)", 14.0);
  for (std::size_t k = 0; k < kidnaps.size(); ++k) {
    const KidnapOutcome& kid = kidnaps[k];
    const double t0 = kid.stamp_s - kBefore_s, t1 = kid.stamp_s + kAfter_s;
    std::vector<double> te, ts;
    Series error{&te, {}, {"3D error", figure::kRed}};
    Series quality{&ts, {}, {"quality", figure::kGreen}};
    Series trace{&ts, {}, {"trace", figure::kBlue}};
    for (const StepError& e : metrics.errors) {
      if (e.stamp_s < t0 || e.stamp_s > t1) continue;
      te.push_back(e.stamp_s);
      error.values.push_back(e.translation_3d_m);
    }
    for (const Step& s : replay.steps) {
      if (s.stamp_s < t0 || s.stamp_s > t1) continue;
      ts.push_back(s.stamp_s);
      quality.values.push_back(s.quality);
      trace.values.push_back(s.covariance_trace);
    }
    const double top = kTop + static_cast<double>(k) * (kHeight + kGapY);
    const std::vector<double> line_t{kid.stamp_s, kid.stamp_s};
    const std::vector<double> threshold_t{t0, t1};
    const std::array<Series, 3> panels{error, quality, trace};
    const std::array<const char*, 3> labels{"3D error, m", "quality (Eq. 9)", "covariance trace"};
    for (std::size_t p = 0; p < panels.size(); ++p) {
      const double left = kLeft + static_cast<double>(p) * (kWidth + kGapX);
      double vmax = 0.0;
      for (const double v : panels[p].values) vmax = std::max(vmax, v);
      if (p == 1) vmax = std::max(vmax, 1.0);
      const figure::Axes a{left, top, kWidth, kHeight, t0, t1, 0.0, vmax > 0.0 ? vmax * 1.05 : 1.0};
      figure::draw_axes(cr, a, "time, s", labels[p]);
      figure::draw_line(cr, a, line_t, {0.0, a.y_hi}, figure::kGrey, 1.5);
      if (p == 1) {
        figure::draw_line(cr, a, threshold_t, {rules.low_quality, rules.low_quality}, figure::kGrey,
                          1.0);
      }
      figure::draw_line(cr, a, *panels[p].times, panels[p].values, panels[p].legend.colour, 1.5);
    }
    const auto seconds = [](const std::optional<double>& v) {
      return v ? figure::tick_label(*v, 0.01) + " s" : std::string("never");
    };
    figure::text(cr, kLeft, top - 8,
                 "kidnap at " + figure::tick_label(kid.stamp_s, 0.1) + " s: quality detects in " +
                     seconds(kid.detect_quality_s) + ", trace in " + seconds(kid.detect_trace_s) +
                     ", recovered in " + seconds(kid.recovery_s),
                 12.0);
  }
  page.save(png);
}

}  // namespace incline::eval
