// The Poincaré sphere figure with off-screen OpenGL (gl_context.hpp: OSMesa or EGL, llvmpipe), supersampled and
// box-filtered.
//
// Every vertex is transformed on the CPU by the same view frame that project()
// uses (eye x right, y up, z toward the viewer, in sphere radii); GL only gets an
// orthographic projection of that eye space, so the figure and project() cannot
// disagree. Drawing order, for a readable figure with exact colors in front:
//   1. back pass, opaque, painter's order, depth written: the back halves of the
//      great circles, the axes, the back parts of the set lines and the back points;
//   2. the translucent front hemisphere (alpha 0.3), depth-tested against pass 1,
//      so whatever lies behind its front surface (back items, the axes inside the
//      sphere) is seen through it, dimmer, while the axis ends in front stay crisp;
//   3. front pass, opaque, no depth test: the outline, the front halves of the great
//      circles, the front parts of the set lines, then the front points — so a front
//      point shows its exact color at its projected center pixel.
// Labels are FreeType glyphs composited after the GL readback and downsampling.
#include "render/sphere.hpp"
#include "framework/core/error.hpp"

#include "render/gl_context.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "render/text.hpp"

namespace poltrack::render {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRadiusFraction = 0.38;  // sphere radius / min(width, height): ~80% diameter with margin
constexpr SphereParts kParts{};
constexpr double kAxisLength = kParts.axis_length;

struct Frame {
  Eigen::Vector3d right, up, dir;  // dir: from the origin toward the viewer
  double scale;                    // output pixels per sphere radius
  double w, h;
  Eigen::Vector3d eye(const Stokes& p) const { return {p.dot(right), p.dot(up), p.dot(dir)}; }
};

Frame make_frame(const SphereView& v) {
  const double az = v.azimuth_deg * kPi / 180.0, el = v.elevation_deg * kPi / 180.0;
  Frame f;
  f.dir = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  // right = s3 x dir (s3 up on screen); at the poles fall back to the azimuth direction.
  Eigen::Vector3d r(-std::sin(az), std::cos(az), 0.0);
  f.right = r;
  f.up = f.dir.cross(f.right);
  f.scale = kRadiusFraction * std::min(v.width, v.height);
  f.w = v.width;
  f.h = v.height;
  return f;
}

struct Vtx {
  float x, y, z;
  std::uint8_t r, g, b, a;
};

using Rgb = std::array<std::uint8_t, 3>;

Vtx vtx(const Eigen::Vector3d& e, Rgb c, std::uint8_t a = 255) {
  return {static_cast<float>(e.x()), static_cast<float>(e.y()), static_cast<float>(e.z()), c[0], c[1], c[2], a};
}

// Triangles of one pass.
struct Batch {
  std::vector<Vtx> tris;

  // A segment in eye space as a screen-aligned quad of `half` (eye units) half-width.
  void segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double half, Rgb c) {
    const double dx = b.x() - a.x(), dy = b.y() - a.y();
    const double len = std::hypot(dx, dy);
    if (!(len > 1e-12)) return;
    const Eigen::Vector3d n(-dy / len * half, dx / len * half, 0.0);
    const Vtx a0 = vtx(a - n, c), a1 = vtx(a + n, c), b0 = vtx(b - n, c), b1 = vtx(b + n, c);
    tris.insert(tris.end(), {a0, b0, b1, a0, b1, a1});
  }

  void disc(const Eigen::Vector3d& center, double radius, int segments, Rgb c) {
    const Vtx m = vtx(center, c);
    for (int i = 0; i < segments; ++i) {
      const double t0 = 2 * kPi * i / segments, t1 = 2 * kPi * (i + 1) / segments;
      const Eigen::Vector3d p0 = center + radius * Eigen::Vector3d(std::cos(t0), std::sin(t0), 0);
      const Eigen::Vector3d p1 = center + radius * Eigen::Vector3d(std::cos(t1), std::sin(t1), 0);
      tris.insert(tris.end(), {m, vtx(p0, c), vtx(p1, c)});
    }
  }

  // An annulus between radius - width and radius: a marker that shows what lies inside it.
  void ring(const Eigen::Vector3d& center, double radius, double width, int segments, Rgb c) {
    const double inner = std::max(0.0, radius - width);
    for (int i = 0; i < segments; ++i) {
      const double t0 = 2 * kPi * i / segments, t1 = 2 * kPi * (i + 1) / segments;
      const Eigen::Vector3d u0(std::cos(t0), std::sin(t0), 0), u1(std::cos(t1), std::sin(t1), 0);
      const Vtx a = vtx(center + inner * u0, c), b = vtx(center + radius * u0, c);
      const Vtx d = vtx(center + inner * u1, c), e = vtx(center + radius * u1, c);
      tris.insert(tris.end(), {a, b, e, a, e, d});
    }
  }

  void draw(const GlApi& gl) const {
    if (tris.empty()) return;
    gl.VertexPointer(3, GL_FLOAT, sizeof(Vtx), &tris[0].x);
    gl.ColorPointer(4, GL_UNSIGNED_BYTE, sizeof(Vtx), &tris[0].r);
    gl.DrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(tris.size()));
  }
};

// Splits the eye-space segment a-b at the view plane z = 0 into its back (z <= 0)
// and front (z > 0) parts.
void split_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double half, Rgb c, Batch& back, Batch& front) {
  const bool fa = a.z() > 0, fb = b.z() > 0;
  if (fa == fb) {
    (fa ? front : back).segment(a, b, half, c);
    return;
  }
  const double t = a.z() / (a.z() - b.z());
  const Eigen::Vector3d m = a + t * (b - a);
  (fa ? front : back).segment(a, m, half, c);
  (fb ? front : back).segment(m, b, half, c);
}

}  // namespace

Projected project(const SphereView& view, const Stokes& p) {
  const Frame f = make_frame(view);
  const Eigen::Vector3d e = f.eye(p);
  return {0.5 * f.w + f.scale * e.x(), 0.5 * f.h - f.scale * e.y(), e.z() > 0};
}

namespace {

constexpr int kCircleSegments = 360;

// Refuses a view or point sets that cannot be drawn.

// The equator and the two principal meridians (back halves lighter and thinner: a
// depth cue) and the three axes.
void add_circles_and_axes(const Frame& f, double px, Batch& back, Batch& front) {
  const Rgb circle_color = kParts.circle, back_circle_color = kParts.back_circle, axis_color = kParts.axis;
  const double circle_half = 0.5 * 1.0 * px, axis_half = 0.5 * 1.2 * px;
  for (int plane = 0; plane < 3; ++plane) {
    auto at = [plane](double t) -> Stokes {
      switch (plane) {
        case 0:
          return {std::cos(t), std::sin(t), 0.0};  // equator, s1-s2
        case 1:
          return {std::cos(t), 0.0, std::sin(t)};  // s1-s3 meridian
        default:
          return {0.0, std::cos(t), std::sin(t)};  // s2-s3 meridian
      }
    };
    // Back halves lighter and thinner than the front ones: a depth cue.
    for (int i = 0; i < kCircleSegments; ++i) {
      const Eigen::Vector3d a = f.eye(at(2 * kPi * i / kCircleSegments));
      const Eigen::Vector3d b = f.eye(at(2 * kPi * (i + 1) / kCircleSegments));
      if (a.z() + b.z() > 0)
        front.segment(a, b, circle_half, circle_color);
      else
        back.segment(a, b, 0.8 * circle_half, back_circle_color);
    }
  }
  for (int k = 0; k < 3; ++k) {
    const Stokes a = Stokes::Unit(k);
    back.segment(f.eye(-kAxisLength * a), f.eye(kAxisLength * a), axis_half, axis_color);
  }
}

// The point sets' trajectories, split where they cross the limb.
void add_lines(const Frame& f, double px, const SphereView& view, const std::vector<PointSet>& sets, Batch& back,
               Batch& front) {
  // Set lines, then points, so points sit on top of every line.
  const double line_half = 0.5 * std::max(1.0, 0.45 * view.point_size) * px;
  for (const auto& set : sets) {
    if (!set.line) continue;
    for (std::size_t i = 1; i < set.points.size(); ++i) {
      if (!all_finite(set.points[i - 1]) || !all_finite(set.points[i])) continue;
      split_segment(f.eye(set.points[i - 1]), f.eye(set.points[i]), line_half, set.color, back, front);
    }
  }
}

void add_points(const Frame& f, double px, const SphereView& view, const std::vector<PointSet>& sets, Batch& back,
                Batch& front) {
  const int s = view.samples;
  // Discs, bigger first, so a small point on a big marker stays visible; then rings on top
  // (a ring shows what lies inside it, e.g. the outputs held at their target).
  std::vector<const PointSet*> order;
  for (const auto& set : sets) order.push_back(&set);
  std::stable_sort(order.begin(), order.end(), [](const PointSet* a, const PointSet* b) {
    return a->ring != b->ring ? b->ring : a->size > b->size;
  });
  for (const PointSet* set : order) {
    const double diameter = view.point_size * set->size;
    const double point_radius = 0.5 * diameter * px;
    const int disc_segments = std::clamp(static_cast<int>(std::ceil(2 * kPi * 0.5 * diameter * s / 2.0)), 12, 48);
    const double ring_width = std::max(1.0, 0.4 * view.point_size) * px;
    for (const Stokes& p : set->points) {
      if (!all_finite(p)) continue;
      const Eigen::Vector3d e = f.eye(p);
      Batch& b = e.z() > 0 ? front : back;
      if (set->ring)
        b.ring(e, point_radius, ring_width, disc_segments, set->color);
      else
        b.disc(e, point_radius, disc_segments, set->color);
    }
  }
}

// The outline of the disk, under the front circles and points.
void add_outline(double px, Batch& front) {
  const Rgb outline_color = kParts.outline;
  // Outline of the disk, drawn in front.
  for (int i = 0; i < kCircleSegments; ++i) {
    const double t0 = 2 * kPi * i / kCircleSegments, t1 = 2 * kPi * (i + 1) / kCircleSegments;
    front.segment({std::cos(t0), std::sin(t0), 0}, {std::cos(t1), std::sin(t1), 0}, 0.5 * 0.8 * px, outline_color);
  }
  // The outline goes under the front circles and points: move it to the front of the batch.
  {
    const std::size_t n_outline = 6 * kCircleSegments;
    std::rotate(front.tris.begin(), front.tris.end() - static_cast<std::ptrdiff_t>(n_outline), front.tris.end());
  }
}

// The front hemisphere in eye space, shaded per vertex (Lambert + a soft highlight).
void add_hemisphere(Batch& sphere) {
  constexpr int kRings = 48, kSlices = 144;
  const Eigen::Vector3d light = Eigen::Vector3d(-0.45, 0.55, 0.70).normalized();
  const Eigen::Vector3d half_vec = (light + Eigen::Vector3d(0, 0, 1)).normalized();
  const double base[3] = {0.70, 0.78, 0.90};
  constexpr std::uint8_t kAlpha = 77;  // 0.30
  auto shade = [&](double theta, double phi) {
    const Eigen::Vector3d n(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    const double diffuse = std::max(0.0, n.dot(light));
    const double spec = std::pow(std::max(0.0, n.dot(half_vec)), 40.0);
    Rgb c;
    for (int k = 0; k < 3; ++k)
      c[k] = static_cast<std::uint8_t>(
          std::lround(255.0 * std::clamp(base[k] * (0.50 + 0.50 * diffuse) + 0.45 * spec, 0.0, 1.0)));
    return vtx(n, c, kAlpha);
  };
  for (int i = 0; i < kRings; ++i) {
    const double t0 = 0.5 * kPi * i / kRings, t1 = 0.5 * kPi * (i + 1) / kRings;
    for (int j = 0; j < kSlices; ++j) {
      const double p0 = 2 * kPi * j / kSlices, p1 = 2 * kPi * (j + 1) / kSlices;
      const Vtx a = shade(t0, p0), b = shade(t1, p0), c = shade(t1, p1), d = shade(t0, p1);
      sphere.tris.insert(sphere.tris.end(), {a, b, c, a, c, d});
    }
  }
}

// The batches into the workspace's framebuffer: back, the translucent sphere, front.
void draw_batches(const GlApi& gl, const SphereView& view, const Frame& f, int W, int H, const Batch& back,
                  const Batch& sphere, const Batch& front) {
  gl.Viewport(0, 0, W, H);
  gl.MatrixMode(GL_PROJECTION);
  gl.LoadIdentity();
  gl.Ortho(-0.5 * f.w / f.scale, 0.5 * f.w / f.scale, -0.5 * f.h / f.scale, 0.5 * f.h / f.scale, -10.0, 10.0);
  gl.MatrixMode(GL_MODELVIEW);
  gl.LoadIdentity();
  gl.Disable(GL_DEPTH_TEST);
  gl.DepthMask(GL_TRUE);  // the previous call may have left it off; glClear must clear depth
  gl.Disable(GL_DITHER);
  gl.Disable(GL_LIGHTING);
  gl.Disable(GL_CULL_FACE);
  gl.ShadeModel(GL_SMOOTH);
  gl.ClearColor(view.background[0] / 255.0f, view.background[1] / 255.0f, view.background[2] / 255.0f, 1.0f);
  gl.ClearDepth(1.0);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  gl.EnableClientState(GL_VERTEX_ARRAY);
  gl.EnableClientState(GL_COLOR_ARRAY);
  gl.Enable(GL_BLEND);
  gl.BlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  gl.Enable(GL_DEPTH_TEST);
  gl.DepthMask(GL_TRUE);
  gl.DepthFunc(GL_ALWAYS);  // painter's order, depth recorded for the sphere pass
  back.draw(gl);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_FALSE);
  sphere.draw(gl);
  gl.Disable(GL_DEPTH_TEST);
  front.draw(gl);
  gl.Finish();
  const GLenum err = gl.GetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("render_sphere: OpenGL error " + std::to_string(err));
}

// The s x s supersampled framebuffer (bottom-up rows) flipped and box-filtered.
Image downsample(const SphereView& view, const std::uint8_t* pixels, int W, int H) {
  const int s = view.samples;
  Image img;
  img.width = view.width;
  img.height = view.height;
  img.rgba.resize(static_cast<std::size_t>(img.width) * img.height * 4);
  const unsigned n = static_cast<unsigned>(s * s);
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      unsigned sum[3] = {0, 0, 0};
      for (int j = 0; j < s; ++j) {
        const std::uint8_t* row = &pixels[4 * (static_cast<std::size_t>(H - 1 - (y * s + j)) * W + x * s)];
        for (int i = 0; i < s; ++i)
          for (int k = 0; k < 3; ++k) sum[k] += row[4 * i + k];
      }
      std::uint8_t* o = img.at(x, y);
      for (int k = 0; k < 3; ++k) o[k] = static_cast<std::uint8_t>((sum[k] + n / 2) / n);
      o[3] = 255;
    }
  }
  return img;
}

void add_labels(const SphereView& view, Image& img) {
  const AxisLabels labels = axis_labels(view);
  for (int k = 0; k < 3; ++k)
    draw_axis_label(img, std::to_string(k + 1), labels.centre[k][0], labels.centre[k][1], labels.em, {0, 0, 0});
}

}  // namespace

void check_sphere_view(const SphereView& view, const std::vector<PointSet>& sets) {
  if (view.width <= 0 || view.height <= 0)
    throw Error(ErrorCategory::bad_input, "render_sphere: width and height must be positive");
  if (view.samples < 1) throw Error(ErrorCategory::bad_input, "render_sphere: samples must be at least 1");
  if (static_cast<long>(view.width) * view.samples > 16384 || static_cast<long>(view.height) * view.samples > 16384)
    throw Error(ErrorCategory::bad_input, "render_sphere: width*samples and height*samples must be at most 16384");
  if (!(view.point_size > 0) || !std::isfinite(view.point_size))
    throw Error(ErrorCategory::bad_input, "render_sphere: point_size must be positive");
  for (const auto& set : sets)
    if (!(set.size > 0) || !std::isfinite(set.size) || set.size > 64)
      throw Error(ErrorCategory::bad_input, "render_sphere: a point set's size must be in (0, 64]");
}

AxisLabels axis_labels(const SphereView& view) {
  const Frame f = make_frame(view);
  AxisLabels out;
  out.em = std::max(10, static_cast<int>(std::lround(0.032 * std::min(view.width, view.height))));
  const double em = out.em;
  for (int k = 0; k < 3; ++k) {
    const Projected tip = project(view, kAxisLength * Stokes::Unit(k));
    double dx = tip.x - 0.5 * f.w, dy = tip.y - 0.5 * f.h;
    const double len = std::hypot(dx, dy);
    if (len < 0.25 * f.scale) {  // axis nearly toward the viewer: label up and to the right
      dx = std::sqrt(0.5);
      dy = -std::sqrt(0.5);
    } else {
      dx /= len;
      dy /= len;
    }
    out.centre[k] = {std::clamp(tip.x + dx * 0.9 * em, em, f.w - em), std::clamp(tip.y + dy * 0.9 * em, em, f.h - em)};
  }
  return out;
}

double sphere_radius_px(const SphereView& view) { return make_frame(view).scale; }

Image render_sphere(const SphereView& view, const std::vector<PointSet>& sets) {
  check_sphere_view(view, sets);
  const Frame f = make_frame(view);
  const int W = view.width * view.samples, H = view.height * view.samples;
  const double px = 1.0 / f.scale;  // one output pixel in eye units

  Batch back, sphere, front;
  add_circles_and_axes(f, px, back, front);
  add_lines(f, px, view, sets, back, front);  // lines, then points, so points sit on top of every line
  add_points(f, px, view, sets, back, front);
  add_outline(px, front);
  add_hemisphere(sphere);

  GlFrame frame(choose_gl_backend(view.renderer), W, H);
  draw_batches(frame.gl(), view, f, W, H, back, sphere, front);
  Image img = downsample(view, frame.pixels(), W, H);
  if (view.labels) add_labels(view, img);
  return img;
}

}  // namespace poltrack::render
