#include "figure.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "incline/mapping/octree_io.hpp"

namespace incline::eval::figure {
namespace {

constexpr const char* kFont = "DejaVu Sans";  // Debian's fonts-dejavu-core

void set_colour(cairo_t* cr, const Colour& c) { cairo_set_source_rgb(cr, c.r, c.g, c.b); }

void stroke_line(cairo_t* cr, double x0, double y0, double x1, double y1, double width) {
  cairo_set_line_width(cr, width);
  cairo_move_to(cr, x0, y0);
  cairo_line_to(cr, x1, y1);
  cairo_stroke(cr);
}

}  // namespace

Colour viridis(double t) {
  static constexpr std::array<std::array<double, 3>, 5> kStops{
      {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};
  t = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const auto i = std::min<std::size_t>(static_cast<std::size_t>(t), kStops.size() - 2);
  const double f = t - static_cast<double>(i);
  const auto mix = [&](int k) { return (kStops[i][k] * (1 - f) + kStops[i + 1][k] * f) / 255.0; };
  return {mix(0), mix(1), mix(2)};
}

Page::Page(int width, int height) : width_(width), height_(height) {
  if (width < 1 || height < 1 || width > 32767 || height > 32767) {
    throw std::invalid_argument("figure: " + std::to_string(width) + " x " +
                                std::to_string(height) + " pixels is not a picture size");
  }
  surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cr_ = cairo_create(surface_);
  if (cairo_status(cr_) != CAIRO_STATUS_SUCCESS) {
    cairo_destroy(cr_);
    cairo_surface_destroy(surface_);
    throw std::runtime_error("figure: cannot create a " + std::to_string(width) + " x " +
                             std::to_string(height) + " picture");
  }
  cairo_select_font_face(cr_, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_source_rgb(cr_, 1.0, 1.0, 1.0);
  cairo_paint(cr_);
}

Page::~Page() {
  cairo_destroy(cr_);
  cairo_surface_destroy(surface_);
}

void Page::save(const std::filesystem::path& path) const {
  cairo_surface_flush(surface_);
  const cairo_status_t s = cairo_surface_write_to_png(surface_, path.string().c_str());
  if (s != CAIRO_STATUS_SUCCESS) {
    throw mapping::MapError(path,
                            std::string("cannot write the PNG: ") + cairo_status_to_string(s));
  }
}

void text(cairo_t* cr, double x, double y, const std::string& s, double size_px, double anchor_x,
          const Colour& c) {
  cairo_set_font_size(cr, size_px);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  set_colour(cr, c);
  cairo_move_to(cr, x - anchor_x * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

std::vector<double> ticks(double lo, double hi, int count) {
  std::vector<double> out;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, count);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) {
    out.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  }
  return out;
}

std::string tick_label(double value, double step) {
  const int decimals =
      step > 0.0 ? std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6) : 2;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

void draw_axes(cairo_t* cr, const Axes& a, const std::string& x_label, const std::string& y_label) {
  set_colour(cr, kBlack);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, a.left, a.top, a.width, a.height);
  cairo_stroke(cr);
  const std::vector<double> xt = ticks(a.x_lo, a.x_hi);
  const double xs = xt.size() > 1 ? xt[1] - xt[0] : 0.0;
  for (const double v : xt) {
    const double x = a.px(v);
    set_colour(cr, kBlack);
    stroke_line(cr, x, a.top + a.height, x, a.top + a.height + 5, 1.0);
    text(cr, x, a.top + a.height + 19, tick_label(v, xs), 12.0, 0.5);
  }
  const std::vector<double> yt = ticks(a.y_lo, a.y_hi, 4);
  const double ys = yt.size() > 1 ? yt[1] - yt[0] : 0.0;
  for (const double v : yt) {
    const double y = a.py(v);
    set_colour(cr, kBlack);
    stroke_line(cr, a.left - 5, y, a.left, y, 1.0);
    text(cr, a.left - 8, y + 4, tick_label(v, ys), 12.0, 1.0);
  }
  text(cr, a.left + 0.5 * a.width, a.top + a.height + 38, x_label, 13.0, 0.5);
  cairo_save(cr);
  cairo_translate(cr, a.left - 52, a.top + 0.5 * a.height);
  cairo_rotate(cr, -M_PI / 2);
  text(cr, 0.0, 0.0, y_label, 13.0, 0.5);
  cairo_restore(cr);
}

void draw_line(cairo_t* cr, const Axes& a, const std::vector<double>& xs,
               const std::vector<double>& ys, const Colour& c, double width_px) {
  const std::size_t n = std::min(xs.size(), ys.size());
  if (n < 2) return;
  cairo_save(cr);
  cairo_rectangle(cr, a.left, a.top, a.width, a.height);
  cairo_clip(cr);
  set_colour(cr, c);
  cairo_set_line_width(cr, width_px);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_move_to(cr, a.px(xs[0]), a.py(ys[0]));
  for (std::size_t i = 1; i < n; ++i) cairo_line_to(cr, a.px(xs[i]), a.py(ys[i]));
  cairo_stroke(cr);
  cairo_restore(cr);
}

void draw_legend(cairo_t* cr, double x, double y, const std::vector<LegendEntry>& entries) {
  constexpr double kRow = 20.0;
  double widest = 0.0;
  cairo_set_font_size(cr, 12.0);
  for (const LegendEntry& e : entries) {
    cairo_text_extents_t ext;
    cairo_text_extents(cr, e.label.c_str(), &ext);
    widest = std::max(widest, ext.x_advance);
  }
  const double w = 42.0 + widest;
  const double h = 8.0 + kRow * static_cast<double>(entries.size());
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_rectangle(cr, x, y, w, h);
  cairo_fill_preserve(cr);
  set_colour(cr, kGrey);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double row = y + 4.0 + kRow * static_cast<double>(i) + kRow / 2;
    set_colour(cr, e.colour);
    if (e.box) {
      cairo_rectangle(cr, x + 8, row - 6, 22, 12);
      cairo_fill(cr);
    } else {
      stroke_line(cr, x + 8, row, x + 30, row, e.line_width_px);
    }
    text(cr, x + 36, row + 4, e.label, 12.0);
  }
}

void draw_colour_bar(cairo_t* cr, double x, double y, double width, double height, double lo,
                     double hi, const std::string& title) {
  text(cr, x, y - 10, title, 12.0);
  constexpr int kSteps = 64;
  for (int i = 0; i < kSteps; ++i) {
    set_colour(cr, viridis(1.0 - (i + 0.5) / kSteps));
    cairo_rectangle(cr, x, y + height * i / kSteps, width, height / kSteps + 0.5);
    cairo_fill(cr);
  }
  set_colour(cr, kBlack);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, x, y, width, height);
  cairo_stroke(cr);
  if (!(hi > lo)) {
    text(cr, x + width + 6, y + height + 4, tick_label(lo, 0.01), 12.0);
    return;
  }
  const std::vector<double> t = ticks(lo, hi, 5);
  const double step = t.size() > 1 ? t[1] - t[0] : 0.01;
  for (const double v : t) {
    const double ty = y + height - (v - lo) / (hi - lo) * height;
    stroke_line(cr, x + width, ty, x + width + 4, ty, 1.0);
    text(cr, x + width + 7, ty + 4, tick_label(v, step), 12.0);
  }
}

void draw_scale_bar(cairo_t* cr, double x, double y, double px_per_m, double max_px) {
  double bar_m = 1.0;
  for (const double m : {2.0, 5.0, 10.0, 20.0, 50.0, 100.0}) {
    if (m * px_per_m <= max_px) bar_m = m;
  }
  const double len = bar_m * px_per_m;
  set_colour(cr, kBlack);
  cairo_rectangle(cr, x, y, len, 5);
  cairo_fill(cr);
  stroke_line(cr, x, y - 3, x, y + 8, 1.0);
  stroke_line(cr, x + len, y - 3, x + len, y + 8, 1.0);
  char label[32];
  std::snprintf(label, sizeof label, "%g m", bar_m);
  text(cr, x + len + 8, y + 7, label, 12.0);
}

Axes grid_axes(const mapping::GridGeometry& g, double left, double top, double px_per_m) {
  Axes a;
  a.left = left;
  a.top = top;
  a.width = g.width * g.resolution_m * px_per_m;
  a.height = g.height * g.resolution_m * px_per_m;
  const bool rotated = g.origin_yaw_rad != 0.0;
  a.x_lo = rotated ? 0.0 : g.origin_x_m;
  a.y_lo = rotated ? 0.0 : g.origin_y_m;
  a.x_hi = a.x_lo + g.width * g.resolution_m;
  a.y_hi = a.y_lo + g.height * g.resolution_m;
  return a;
}

std::array<float, 2> elevation_range(const mapping::ElevationGrid& grid) {
  float lo = std::numeric_limits<float>::infinity();
  float hi = -lo;
  for (std::size_t i = 0; i < grid.geometry.cells(); ++i) {
    if (grid.traversable(i)) {
      lo = std::min(lo, grid.elevation_m[i]);
      hi = std::max(hi, grid.elevation_m[i]);
    }
  }
  if (!(lo <= hi)) lo = hi = 0.0F;
  return {lo, hi};
}

void paint_cells(cairo_t* cr, const Axes& axes, int width, int height,
                 const std::vector<std::uint32_t>& rgb) {
  if (width < 1 || height < 1) return;
  cairo_surface_t* img = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(img);
    throw std::invalid_argument("figure: a " + std::to_string(width) + " x " +
                                std::to_string(height) + " grid is too large to draw");
  }
  cairo_surface_flush(img);
  unsigned char* data = cairo_image_surface_get_data(img);
  const int stride = cairo_image_surface_get_stride(img);
  for (int r = 0; r < height; ++r) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(r) * stride);
    for (int c = 0; c < width; ++c) {
      row[c] = rgb[static_cast<std::size_t>(r) * static_cast<std::size_t>(width) +
                   static_cast<std::size_t>(c)];
    }
  }
  cairo_surface_mark_dirty(img);
  cairo_save(cr);
  cairo_rectangle(cr, axes.left, axes.top, axes.width, axes.height);
  cairo_clip(cr);
  cairo_translate(cr, axes.left, axes.top);
  cairo_scale(cr, axes.width / width, axes.height / height);
  cairo_set_source_surface(cr, img, 0.0, 0.0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(img);
}

}  // namespace incline::eval::figure
