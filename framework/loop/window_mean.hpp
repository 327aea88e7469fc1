// The mean Stokes vector over the end of a period — what an integrating polarimeter
// reads (docs/design.md §2, §4) — from the output SOP at n + 1 equally spaced instants
// of the period, t_i = i / n (n even, >= 2).
//
// Each component is the piecewise-quadratic interpolant through the nodes, two
// sub-intervals a panel (the one Simpson's rule integrates), integrated exactly over
// the window's share of each panel. A window over the whole period is Simpson's rule.
// The mean of unit vectors that move has norm < 1 (the reading's DOP drops); for a
// steady rotation by phi within the window the part across the axis shrinks by
// sinc(phi / 2) (tests/test_window_mean.cpp).
#pragma once

#include <span>

#include "framework/core/stokes.hpp"

namespace poltrack {

// The mean over the last `window` of the period, window in (0, 1].
Stokes window_mean(std::span<const Stokes> nodes, double window);

}  // namespace poltrack
