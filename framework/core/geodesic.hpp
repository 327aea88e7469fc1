// The great circle between two SOPs at constant angular speed (slerp): the input SOP
// between two control instants when a plant knows no better (loop/plant.hpp,
// Drift::within), and the interpolant of measured series.
#pragma once

#include <span>

#include "framework/core/stokes.hpp"

namespace poltrack {

// The SOP a fraction f in [0, 1] of the way from unit `a` to unit `b` along the
// shorter great circle, at constant angular speed: a at f = 0, b at f = 1 (to an ulp).
// Degenerate cases are defined and finite: equal (or nearly) SOPs give the normalized
// chord's point; antipodal ones turn through a fixed perpendicular of a (s1 x a, or
// s2 x a when a is on the s1 axis), so the path is the same for any caller.
Stokes slerp_sop(const Stokes& a, const Stokes& b, double f);

// The same great circle at the n + 1 equally spaced fractions i / n, i = 0..n, of the
// way, n = nodes.size() - 1 >= 1: nodes[0] = a, nodes[n] = b, and between them
// slerp_sop(a, b, i / n) to within 1e-12 (one sincos for the whole path).
void geodesic_nodes(const Stokes& a, const Stokes& b, std::span<Stokes> nodes);

}  // namespace poltrack
