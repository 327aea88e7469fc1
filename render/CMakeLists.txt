# Headless figures: the Poincaré sphere with OSMesa (no X server), PNG output,
# FreeType axis labels; figures from a results folder (figures.cpp, trace_file.cpp);
# time series, comparison, ECDF and SOP-speed figures with PLplot.
add_library(poltrack_render STATIC image.cpp sphere.cpp osmesa_api.cpp text.cpp figures.cpp trace_file.cpp timeseries.cpp
  # the MP4 trace animation: frames in parallel with oneTBB, ffmpeg encodes
  animation.cpp
  # 2D figures with PLplot pngcairo (plplot_figure.cpp), read from CSV exports (csv_table.cpp)
  # and, for the SOP speeds, from the traces
  csv_table.cpp plplot_figure.cpp comparison.cpp ecdf.cpp sop_speeds.cpp
  # what figures print: rounded numbers, labels with units
  labels.cpp
  # the sphere with its caption in every format (PNG from GL, SVG and PDF in 2D)
  sphere_figure.cpp
  # one look per strategy label in every figure
  strategy_style.cpp
  # intervals of the mean inside a metric's range, from the per-trial values
  trial_values.cpp bootstrap.cpp
  # per-trial distributions per sweep point
  distribution.cpp)
add_library(poltrack::render ALIAS poltrack_render)
# The 2D figures each keep their own cmap0 layout and helpers under the same names.
set_source_files_properties(ecdf.cpp sop_speeds.cpp distribution.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# It reads only a results folder (manifest.json, CSV exports, traces): of the
# framework it needs the SOP math and the names of what poltrack writes alone.
target_link_libraries(poltrack_render
  PUBLIC poltrack::format
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::PLPLOTCXX PNG::PNG Freetype::Freetype TBB::tbb Boost::headers
  ${CMAKE_DL_LIBS})
# OSMesa is loaded at the first sphere figure (osmesa_api.cpp), not linked: linked, it
# and its LLVM were 45 MB of every process's resident memory. Its headers give the types.
target_include_directories(poltrack_render PRIVATE ${OSMESA_INCLUDE_DIRS})
find_library(POLTRACK_OSMESA_LINK NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
get_filename_component(POLTRACK_OSMESA_REAL "${POLTRACK_OSMESA_LINK}" REALPATH)
set_source_files_properties(osmesa_api.cpp PROPERTIES COMPILE_DEFINITIONS POLTRACK_OSMESA_LIBRARY="${POLTRACK_OSMESA_REAL}")
# Compiled-in label font; text.cpp also searches a few DejaVu paths at run time.
set(POLTRACK_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH "Font for figure labels")
target_compile_definitions(poltrack_render PRIVATE POLTRACK_FONT_PATH="${POLTRACK_FONT_PATH}")
