// The file formats of a figure: the names a configuration's `render: {formats: [...]}`
// gives (framework/format/figure_options.hpp's figure_formats()), as render draws them
// (plplot_figure.cpp maps each to its PLplot device, sphere.hpp draws the sphere in each).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace poltrack::render {

// In the order of layout::kFigureFormats (framework/format/results_layout.hpp).
enum class FigureFormat { png, svg, pdf };

// Throws poltrack::Error (bad_input) for a name that is not a format, or no name.
std::vector<FigureFormat> figure_formats_of(const std::vector<std::string>& names);
std::string_view extension_of(FigureFormat f);  // "png", "svg", "pdf"

}  // namespace poltrack::render
