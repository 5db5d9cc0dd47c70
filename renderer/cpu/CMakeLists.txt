# The renderer's API-agnostic algorithms: the stereo pass's lens grids and the atlas
# coverage map, pure CPU code (core only), so their tests and benchmarks need no GL.
add_library(panoview_renderer_cpu STATIC
  src/lens_grid.cpp
  src/direct_lens_grid.cpp
  src/atlas_coverage.cpp
  src/depth_parallax.cpp
  src/depth_span_map.cpp)
add_library(panoview::renderer_cpu ALIAS panoview_renderer_cpu)
target_include_directories(panoview_renderer_cpu PUBLIC include)
target_link_libraries(panoview_renderer_cpu PUBLIC panoview::core)
