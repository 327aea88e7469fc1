#include "render/sphere_figure.hpp"

#include <plstream.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/plplot_figure.hpp"
#include "render/text.hpp"

namespace poltrack::render {
namespace fs = std::filesystem;

namespace {

constexpr double kPi = std::numbers::pi;
using Rgb = std::array<std::uint8_t, 3>;

// Where the caption's pieces sit, in pixels (y down), the same for every format.
struct CaptionLayout {
  int em = 12, title_em = 12;
  double margin = 8, line = 16;
  double legend_x = 8, legend_y = 0;  // the first row's baseline
  double swatch = 10;                 // a legend marker's diameter
};

CaptionLayout layout_of(const SphereView& view, const SphereCaption& c) {
  CaptionLayout l;
  const int side = std::min(view.width, view.height);
  l.em = std::max(9, static_cast<int>(std::lround(0.024 * side)));
  l.margin = 0.7 * l.em;
  l.line = 1.35 * l.em;
  l.swatch = 0.75 * l.em;
  // The title keeps clear of the axis labels in its band: shrunk until it fits.
  const AxisLabels labels = axis_labels(view);
  l.title_em = l.em;
  for (; l.title_em > 8; --l.title_em) {
    const double bottom = l.margin + c.title.size() * 1.35 * l.title_em;
    double limit = view.width - l.margin;
    for (const auto& p : labels.centre)
      if (p[1] - labels.em < bottom) limit = std::min(limit, p[0] - 0.8 * labels.em);
    double widest = 0;
    for (const auto& t : c.title) widest = std::max(widest, text_width(t, l.title_em));
    if (l.margin + widest <= limit) break;
  }
  // The legend at the bottom left, or right when an axis label is nearer the left.
  const double rows = static_cast<double>(c.legend.size());
  l.legend_y = view.height - l.margin - (rows - 1) * l.line - 0.3 * l.em;
  double near_left = 1e300, near_right = 1e300;
  for (const auto& p : labels.centre)
    if (p[1] > l.legend_y - l.line) {
      near_left = std::min(near_left, p[0]);
      near_right = std::min(near_right, view.width - p[0]);
    }
  double widest = 0;
  for (const auto& e : c.legend) widest = std::max(widest, text_width(e.text, l.em));
  const double width = l.swatch + 0.6 * l.em + widest;
  l.legend_x = near_left >= near_right ? l.margin : view.width - l.margin - width;
  return l;
}

// A disc or ring of diameter d at (cx, cy), coverage-sampled 4 × 4 per pixel.
void draw_marker(Image& img, double cx, double cy, double d, bool ring, Rgb color) {
  const double r = 0.5 * d, inner = ring ? std::max(0.0, r - std::max(1.5, 0.28 * d)) : -1.0;
  for (int y = static_cast<int>(cy - r) - 1; y <= static_cast<int>(cy + r) + 1; ++y)
    for (int x = static_cast<int>(cx - r) - 1; x <= static_cast<int>(cx + r) + 1; ++x) {
      if (x < 0 || y < 0 || x >= img.width || y >= img.height) continue;
      int hits = 0;
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          const double dist = std::hypot(x + (i + 0.5) / 4 - cx, y + (j + 0.5) / 4 - cy);
          hits += dist <= r && dist >= inner;
        }
      if (hits == 0) continue;
      std::uint8_t* p = img.at(x, y);
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>((p[k] * (16 - hits) + color[k] * hits + 8) / 16);
    }
}

}  // namespace

std::vector<SphereLegendEntry> trial_legend() {
  return {{"input SOP (before the controller)", kInputSopColor, false},
          {"output SOP (after it)", kOutputSopColor, false},
          {"target", kTargetColor, true}};
}

void draw_caption(Image& img, const SphereView& view, const SphereCaption& c) {
  const CaptionLayout l = layout_of(view, c);
  for (std::size_t i = 0; i < c.title.size(); ++i)
    draw_text(img, c.title[i], l.margin, l.margin + (i + 0.8) * 1.35 * l.title_em, l.title_em, TextAlign::left,
              {0, 0, 0});
  if (!c.stamp.empty())
    draw_text(img, c.stamp, view.width - l.margin, l.margin + 0.8 * 1.35 * l.em, l.em, TextAlign::right, {0, 0, 0});
  for (std::size_t i = 0; i < c.legend.size(); ++i) {
    const double y = l.legend_y + static_cast<double>(i) * l.line;
    draw_marker(img, l.legend_x + 0.5 * l.swatch, y - 0.35 * l.em, l.swatch, c.legend[i].ring, c.legend[i].color);
    draw_text(img, c.legend[i].text, l.legend_x + l.swatch + 0.6 * l.em, y, l.em, TextAlign::left, {0, 0, 0});
  }
}

namespace {

// The vector drawing: PLplot world coordinates are pixels, y up.
class VectorSphere {
 public:
  VectorSphere(PlplotFigure& out, const SphereView& view) : out_(out), view_(view), r_(sphere_radius_px(view)) {
    out_->vpor(0, 1, 0, 1);
    out_->wind(0, view.width, 0, view.height);
  }

  void color(Rgb c, double alpha = 1.0) {
    out_->scol0a(1, c[0], c[1], c[2], alpha);
    out_->col0(1);
  }

  // The three great circles and the axes; front or back halves.
  void circles_and_axes(bool front) {
    const SphereParts parts;
    color(front ? parts.circle : parts.back_circle);
    out_->width(front ? 1.0 : 0.8);
    for (int plane = 0; plane < 3; ++plane) {
      std::vector<PLFLT> x, y;
      for (int i = 0; i <= 360; ++i) {
        const double t = 2 * kPi * i / 360;
        const Stokes s = plane == 0   ? Stokes(std::cos(t), std::sin(t), 0.0)
                         : plane == 1 ? Stokes(std::cos(t), 0.0, std::sin(t))
                                      : Stokes(0.0, std::cos(t), std::sin(t));
        const Projected p = project(view_, s);
        if (p.front == front) {
          x.push_back(p.x);
          y.push_back(view_.height - p.y);
        } else {
          flush(x, y);
        }
      }
      flush(x, y);
    }
    if (front) return;
    color(parts.axis);
    out_->width(1.2);
    for (int k = 0; k < 3; ++k) {
      const Projected a = project(view_, -parts.axis_length * Stokes::Unit(k)),
                      b = project(view_, parts.axis_length * Stokes::Unit(k));
      PLFLT x[2] = {a.x, b.x}, y[2] = {view_.height - a.y, view_.height - b.y};
      out_->line(2, x, y);
    }
  }

  // The translucent body and, over the front, its outline.
  void body() {
    const SphereParts parts;
    const double cx = 0.5 * view_.width, cy = 0.5 * view_.height;
    color(parts.body, parts.body_alpha);
    disc(cx, cy, r_, 180);
    // A soft highlight toward the light (up and to the left), as the shaded GL sphere has.
    for (int k = 1; k <= 5; ++k) {
      color({255, 255, 255}, 0.07);
      disc(cx - 0.28 * r_ * k / 5.0, cy + 0.34 * r_ * k / 5.0, r_ * (1.0 - 0.17 * k), 120);
    }
  }

  void outline() {
    color(SphereParts{}.outline);
    out_->width(0.8);
    std::vector<PLFLT> x, y;
    for (int i = 0; i <= 360; ++i) {
      x.push_back(0.5 * view_.width + r_ * std::cos(2 * kPi * i / 360));
      y.push_back(0.5 * view_.height + r_ * std::sin(2 * kPi * i / 360));
    }
    out_->line(static_cast<PLINT>(x.size()), x.data(), y.data());
  }

  // One set's line and markers on one hemisphere.
  void set(const PointSet& s, bool front) {
    const double d = view_.point_size * s.size;
    color(s.color);
    if (s.line) {
      out_->width(std::max(1.0, 0.45 * view_.point_size));
      std::vector<PLFLT> x, y;
      for (const Stokes& p : s.points) {
        const Projected q = all_finite(p) ? project(view_, p) : Projected{0, 0, !front};
        if (q.front != front) {
          flush(x, y);
          continue;
        }
        if (!x.empty() && std::hypot(q.x - x.back(), view_.height - q.y - y.back()) < 0.5) continue;
        x.push_back(q.x);
        y.push_back(view_.height - q.y);
      }
      flush(x, y);
    }
    double lx = -1e9, ly = -1e9;
    for (const Stokes& p : s.points) {
      if (!all_finite(p)) continue;
      const Projected q = project(view_, p);
      if (q.front != front || std::hypot(q.x - lx, q.y - ly) < d / 3) continue;
      lx = q.x;
      ly = q.y;
      if (s.ring)
        ring(q.x, view_.height - q.y, 0.5 * d, std::max(1.0, 0.4 * view_.point_size));
      else
        disc(q.x, view_.height - q.y, 0.5 * d, d < 8 ? 10 : 24);
    }
  }

  void labels() {
    const AxisLabels l = axis_labels(view_);
    color({0, 0, 0});
    out_->schr(0.0, out_.char_scale(0.72 * l.em));
    for (int k = 0; k < 3; ++k) {
      const std::string t = "S#d" + std::to_string(k + 1) + "#u";
      out_->ptex(l.centre[k][0], view_.height - l.centre[k][1] - 0.36 * l.em, 1, 0, 0.5, t.c_str());
    }
  }

  void caption(const SphereCaption& c) {
    const CaptionLayout l = layout_of(view_, c);
    color({0, 0, 0});
    out_->schr(0.0, out_.char_scale(0.72 * l.title_em));
    for (std::size_t i = 0; i < c.title.size(); ++i)
      text(l.margin, l.margin + (i + 0.8) * 1.35 * l.title_em, 0.0, c.title[i]);
    out_->schr(0.0, out_.char_scale(0.72 * l.em));
    if (!c.stamp.empty()) text(view_.width - l.margin, l.margin + 0.8 * 1.35 * l.em, 1.0, c.stamp);
    for (std::size_t i = 0; i < c.legend.size(); ++i) {
      const double y = l.legend_y + static_cast<double>(i) * l.line;
      color(c.legend[i].color);
      const double cx = l.legend_x + 0.5 * l.swatch, cy = view_.height - (y - 0.35 * l.em);
      if (c.legend[i].ring)
        ring(cx, cy, 0.5 * l.swatch, std::max(1.5, 0.28 * l.swatch));
      else
        disc(cx, cy, 0.5 * l.swatch, 24);
      color({0, 0, 0});
      text(l.legend_x + l.swatch + 0.6 * l.em, y, 0.0, c.legend[i].text);
    }
  }

 private:
  void flush(std::vector<PLFLT>& x, std::vector<PLFLT>& y) {
    if (x.size() >= 2) out_->line(static_cast<PLINT>(x.size()), x.data(), y.data());
    x.clear();
    y.clear();
  }
  void disc(double cx, double cy, double r, int n) {
    std::vector<PLFLT> x(static_cast<std::size_t>(n)), y(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      x[static_cast<std::size_t>(i)] = cx + r * std::cos(2 * kPi * i / n);
      y[static_cast<std::size_t>(i)] = cy + r * std::sin(2 * kPi * i / n);
    }
    out_->fill(n, x.data(), y.data());
  }
  void ring(double cx, double cy, double r, double w) {
    out_->width(w);
    std::vector<PLFLT> x, y;
    for (int i = 0; i <= 24; ++i) {
      x.push_back(cx + (r - 0.5 * w) * std::cos(2 * kPi * i / 24));
      y.push_back(cy + (r - 0.5 * w) * std::sin(2 * kPi * i / 24));
    }
    out_->line(static_cast<PLINT>(x.size()), x.data(), y.data());
  }
  // Text with its baseline at pixel row `baseline` (y down); `just` 0 left, 1 right.
  void text(double x, double baseline, double just, const std::string& t) {
    out_->ptex(x, view_.height - baseline, 1, 0, just, pl_text(t).c_str());
  }

  PlplotFigure& out_;
  const SphereView& view_;
  double r_;
};

void draw_vector(PlplotFigure& out, const SphereView& view, const std::vector<PointSet>& sets,
                 const SphereCaption& caption) {
  VectorSphere v(out, view);
  std::vector<const PointSet*> order;  // lines and discs before rings, as the GL figure
  for (const auto& s : sets) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(),
                   [](const PointSet* a, const PointSet* b) { return !a->ring && b->ring; });
  v.circles_and_axes(false);
  for (const PointSet* s : order) v.set(*s, false);
  v.body();
  v.circles_and_axes(true);
  v.outline();
  for (const PointSet* s : order) v.set(*s, true);
  if (view.labels) v.labels();
  v.caption(caption);
}

}  // namespace

std::vector<fs::path> write_sphere_figure(const SphereView& view, const std::vector<PointSet>& sets,
                                          const SphereCaption& caption, const std::vector<FigureFormat>& formats,
                                          const fs::path& stem) {
  check_sphere_view(view, sets);
  std::vector<fs::path> files;
  const Rgb bg = view.background;
  for (const FigureFormat f : formats) {
    fs::path file = stem;
    file += "." + std::string(extension_of(f));
    if (f == FigureFormat::png) {
      Image img = render_sphere(view, sets);
      draw_caption(img, view, caption);
      write_png(file, img);
    } else {
      PlplotFigure out(file, f, view.width, view.height, {{bg[0], bg[1], bg[2]}, {0, 0, 0}});
      draw_vector(out, view, sets, caption);
      out.commit();
    }
    files.push_back(file);
  }
  return files;
}

}  // namespace poltrack::render
