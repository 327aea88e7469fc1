// The Poincaré sphere figure, rendered off-screen with OSMesa (no X server):
// a translucent shaded unit sphere, its equator and the two principal meridians
// (s1-s3 and s2-s3 planes), the S1/S2/S3 axes with labels, and point sets — the
// controller's input SOP trajectory (green), the output (red), targets (black) —
// the look of the paper's tracking figure.
//
// Projection: orthographic, looking at the origin from azimuth `azimuth_deg`
// (from +s1 toward +s2) and elevation `elevation_deg` (from the equator toward
// +s3); s3 is up on screen. project() gives the pixel a Stokes point lands on,
// so tests can check pixels at known SOPs.
// Thread-safe: each call creates and destroys its own OSMesa context.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "framework/core/stokes.hpp"
#include "render/image.hpp"

namespace poltrack::render {

struct SphereView {
  int width = 800, height = 800;  // pixels
  double azimuth_deg = 35.0;
  double elevation_deg = 25.0;
  double point_size = 4.0;  // pixels, diameter of a plotted SOP
  int samples = 4;          // supersampling factor per axis (1 = none)
  std::array<std::uint8_t, 3> background{255, 255, 255};
  bool labels = true;             // S1, S2, S3 at the axis ends
  std::string renderer = "auto";  // off-screen OpenGL: auto, osmesa or egl (gl_context.hpp)
};

struct PointSet {
  std::vector<Stokes> points;
  std::array<std::uint8_t, 3> color{0, 0, 0};
  bool line = false;  // also join consecutive points
  double size = 1.0;  // point diameter in units of SphereView::point_size
  bool ring = false;  // hollow markers, drawn over the discs of every set
};

// Pixel (x right, y down) where the Stokes point p is drawn, and whether p is on
// the visible (front) hemisphere.
struct Projected {
  double x, y;
  bool front;
};
Projected project(const SphereView& view, const Stokes& p);

Image render_sphere(const SphereView& view, const std::vector<PointSet>& sets);

// Throws poltrack::Error (bad_input) for a view or point set render_sphere refuses.
void check_sphere_view(const SphereView& view, const std::vector<PointSet>& sets);

// Where the S1, S2, S3 labels sit (centres, pixels) and their height, for figures that
// draw the sphere in another way (sphere_figure.hpp) or keep clear of them.
struct AxisLabels {
  std::array<std::array<double, 2>, 3> centre{};
  int em = 10;
};
AxisLabels axis_labels(const SphereView& view);
double sphere_radius_px(const SphereView& view);  // the unit sphere's radius on screen

// The look both drawings (GL here, 2D in sphere_figure.cpp) share.
struct SphereParts {
  double axis_length = 1.2;  // the axes run from -axis_length to +axis_length
  std::array<std::uint8_t, 3> circle{85, 85, 85}, back_circle{165, 165, 165}, axis{60, 60, 60}, outline{140, 148, 160},
      body{179, 199, 230};
  double body_alpha = 0.30;
};

}  // namespace poltrack::render
