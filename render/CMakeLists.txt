# Headless figures: the Poincaré sphere with off-screen OpenGL (OSMesa or EGL, no X server), PNG output,
# FreeType axis labels; figures from a results folder (figures.cpp, trace_file.cpp);
# time series, comparison, ECDF and SOP-speed figures with PLplot.
add_library(poltrack_render STATIC image.cpp sphere.cpp text.cpp figures.cpp trace_file.cpp timeseries.cpp
  # the MP4 trace animation: frames in parallel with oneTBB, ffmpeg encodes
  animation.cpp
  # the sphere's OpenGL: OSMesa or EGL surfaceless, chosen at run time
  gl_context.cpp osmesa_context.cpp egl_context.cpp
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
  distribution.cpp
  # report.html: the folder on one page
  html.cpp report.cpp report_conditions.cpp report_tables.cpp
  # a two-axis sweep as a map, a panel per strategy
  heatmap.cpp
  # the chord over time, mean over the traced trials
  timeline.cpp)
add_library(poltrack::render ALIAS poltrack_render)
# The 2D figures each keep their own cmap0 layout and helpers under the same names.
set_source_files_properties(ecdf.cpp sop_speeds.cpp distribution.cpp heatmap.cpp timeline.cpp osmesa_context.cpp egl_context.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# It reads only a results folder (manifest.json, CSV exports, traces): of the
# framework it needs the SOP math and the names of what poltrack writes alone.
target_link_libraries(poltrack_render
  PUBLIC poltrack::format
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json PkgConfig::PLPLOTCXX PNG::PNG Freetype::Freetype TBB::tbb Boost::headers
  ${CMAKE_DL_LIBS})
# OSMesa and EGL are loaded at the first sphere figure (gl_context.hpp), not linked:
# linked, OSMesa and its LLVM were 45 MB of every process's resident memory. The GL and
# EGL headers give the types; OSMesa's three calls are declared in osmesa_context.cpp,
# so a build needs no OSMesa (Mesa 25.1 dropped it). Where OSMesa is installed its file
# is loaded first, then its soname.
find_library(POLTRACK_OSMESA_LINK NAMES OSMesa libOSMesa.so.8)
if(POLTRACK_OSMESA_LINK)
  get_filename_component(POLTRACK_OSMESA_REAL "${POLTRACK_OSMESA_LINK}" REALPATH)
  set_source_files_properties(osmesa_context.cpp PROPERTIES COMPILE_DEFINITIONS POLTRACK_OSMESA_LIBRARY="${POLTRACK_OSMESA_REAL}")
endif()
find_path(POLTRACK_GL_INCLUDE GL/gl.h REQUIRED)
find_path(POLTRACK_EGL_INCLUDE EGL/egl.h REQUIRED)
target_include_directories(poltrack_render PRIVATE ${POLTRACK_GL_INCLUDE} ${POLTRACK_EGL_INCLUDE})
# Compiled-in label font; text.cpp also searches a few DejaVu paths at run time.
set(POLTRACK_FONT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf" CACHE FILEPATH "Font for figure labels")
target_compile_definitions(poltrack_render PRIVATE POLTRACK_FONT_PATH="${POLTRACK_FONT_PATH}")
