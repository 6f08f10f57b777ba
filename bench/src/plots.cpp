#include "incline/eval/plots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "incline/mapping/canvas.hpp"

namespace incline::eval {
namespace {

using mapping::Canvas;
using mapping::Rgb;

std::string fmt(double v, const char* f = "%.2f") {
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// One panel: `values` against `times`, axes from 0 to the maxima.
void panel(Canvas& c, int x0, int y0, int w, int h, const std::vector<double>& times,
           const std::vector<double>& values, const std::string& label, Rgb colour) {
  c.fill(x0, y0, x0 + w, y0 + 1, mapping::kBlack);
  c.fill(x0, y0 + h, x0 + w, y0 + h + 1, mapping::kBlack);
  c.fill(x0, y0, x0 + 1, y0 + h, mapping::kBlack);
  c.fill(x0 + w, y0, x0 + w + 1, y0 + h + 1, mapping::kBlack);
  c.text(x0 + 8, y0 - 18, label);
  if (times.empty()) return;
  const double t0 = times.front();
  const double t1 = std::max(times.back(), t0 + 1e-9);
  double vmax = 0.0;
  for (const double v : values) vmax = std::max(vmax, v);
  vmax = vmax > 0.0 ? vmax * 1.05 : 1.0;
  c.text(x0 - 70, y0 - 4, fmt(vmax, vmax < 0.1 ? "%.3f" : "%.2f"));
  c.text(x0 - 22, y0 + h - 10, "0");
  const auto px = [&](double t) {
    return x0 + static_cast<int>(std::lround((t - t0) / (t1 - t0) * w));
  };
  const auto py = [&](double v) { return y0 + h - static_cast<int>(std::lround(v / vmax * h)); };
  for (std::size_t i = 1; i < times.size(); ++i) {
    c.line(px(times[i - 1]), py(values[i - 1]), px(times[i]), py(values[i]), colour, 2);
  }
}

}  // namespace

void plot_trajectories(const mapping::ElevationGrid& grid, const std::vector<StampedPose>& truth,
                       const Replay& replay, const std::filesystem::path& png) {
  const mapping::GridGeometry& g = grid.geometry;
  const int s = std::clamp(static_cast<int>(1200 / std::max(g.width, g.height)), 1, 8);
  const int margin = 16;
  Canvas c(g.width * s + 2 * margin + 200, g.height * s + 2 * margin + 30);
  float zmin = INFINITY, zmax = -INFINITY;
  for (std::size_t i = 0; i < g.cells(); ++i) {
    if (grid.traversable(i)) {
      zmin = std::min(zmin, grid.elevation_m[i]);
      zmax = std::max(zmax, grid.elevation_m[i]);
    }
  }
  const double span = std::max(1e-6, static_cast<double>(zmax - zmin));
  for (int r = 0; r < g.height; ++r) {
    for (int col = 0; col < g.width; ++col) {
      const std::size_t i = grid.index(col, r);
      Rgb rgb{150, 150, 150};
      if (grid.occupancy[i] >= 50) {
        rgb = mapping::kBlack;
      } else if (grid.traversable(i)) {
        const Rgb v = mapping::viridis((grid.elevation_m[i] - zmin) / span);
        // Paler, so the trajectories stand out.
        for (int k = 0; k < 3; ++k) rgb[k] = static_cast<std::uint8_t>((v[k] + 2 * 255) / 3);
      }
      const int y = margin + (g.height - 1 - r) * s;
      c.fill(margin + col * s, y, margin + (col + 1) * s, y + s, rgb);
    }
  }
  // Map frame -> pixel, with the grid's rotation.
  const double cy = std::cos(g.origin_yaw_rad), sy = std::sin(g.origin_yaw_rad);
  const auto to_px = [&](const Eigen::Vector3d& p, int& x, int& y) {
    const double dx = p.x() - g.origin_x_m, dy = p.y() - g.origin_y_m;
    const double u = (cy * dx + sy * dy) / g.resolution_m;
    const double v = (-sy * dx + cy * dy) / g.resolution_m;
    x = margin + static_cast<int>(std::lround(u * s));
    y = margin + static_cast<int>(std::lround((g.height - v) * s));
  };
  const auto draw = [&](const std::function<bool(std::size_t, Eigen::Vector3d&)>& at, Rgb rgb,
                        int width) {
    int px = 0, py = 0;
    bool have = false;
    Eigen::Vector3d p;
    for (std::size_t i = 0; at(i, p); ++i) {
      int x = 0, y = 0;
      to_px(p, x, y);
      if (have) c.line(px, py, x, y, rgb, width);
      px = x;
      py = y;
      have = true;
    }
  };
  draw(
      [&](std::size_t i, Eigen::Vector3d& p) {
        if (i >= truth.size()) return false;
        p = truth[i].pose.translation();
        return true;
      },
      {255, 255, 255}, 4);
  draw(
      [&](std::size_t i, Eigen::Vector3d& p) {
        if (i >= truth.size()) return false;
        p = truth[i].pose.translation();
        return true;
      },
      mapping::kBlack, 1);
  draw(
      [&](std::size_t i, Eigen::Vector3d& p) {
        if (i >= replay.steps.size()) return false;
        p = replay.steps[i].pose.translation();
        return true;
      },
      {220, 30, 30}, 2);
  const int lx = margin + g.width * s + 20;
  c.fill(lx, margin + 20, lx + 24, margin + 26, mapping::kBlack);
  c.text(lx + 32, margin + 16, "truth");
  c.fill(lx, margin + 44, lx + 24, margin + 50, {220, 30, 30});
  c.text(lx + 32, margin + 40, "estimate");
  c.text(lx, margin + 80, "elevation");
  c.text(lx, margin + 100, fmt(zmin) + " ..");
  c.text(lx, margin + 120, fmt(zmax) + " m");
  double bar_m = 1.0;
  for (const double m : {2.0, 5.0, 10.0, 20.0, 50.0}) {
    if (m / g.resolution_m * s <= g.width * s / 4.0) bar_m = m;
  }
  const int bar = static_cast<int>(std::lround(bar_m / g.resolution_m * s));
  c.fill(margin, margin + g.height * s + 10, margin + bar, margin + g.height * s + 16,
         mapping::kBlack);
  c.text(margin + bar + 8, margin + g.height * s + 6, fmt(bar_m, "%g") + " m");
  c.save(png);
}

void plot_errors(const Metrics& metrics, const Replay& replay, const std::filesystem::path& png) {
  std::vector<double> t, trans, yaw, tq, quality;
  for (const StepError& e : metrics.errors) {
    t.push_back(e.stamp_s);
    trans.push_back(e.translation_3d_m);
    yaw.push_back(e.yaw_rad);
  }
  for (const Step& s : replay.steps) {
    tq.push_back(s.stamp_s);
    quality.push_back(s.quality);
  }
  const int w = 900, h = 160, x0 = 90;
  Canvas c(x0 + w + 30, 3 * (h + 50) + 50);
  panel(c, x0, 40, w, h, t, trans, "translation error (3D), m", {220, 30, 30});
  panel(c, x0, 40 + (h + 50), w, h, t, yaw, "yaw error, rad", {30, 90, 200});
  panel(c, x0, 40 + 2 * (h + 50), w, h, tq, quality, "quality", {30, 150, 60});
  if (!t.empty()) {
    c.text(x0, 40 + 3 * (h + 50) - 30,
           "time " + fmt(t.front(), "%.0f") + " .. " + fmt(t.back(), "%.0f") + " s");
  }
  c.save(png);
}

}  // namespace incline::eval
