# Benchmarks (Google Benchmark). Speed is measured here and written down in
# docs/performance.md with the machine and GL renderer, never asserted by a test.
find_package(benchmark REQUIRED)
# Shared by the benchmark binaries: the copy bandwidth every stage is read against, and
# where the inputs are (the build's paths, or a bundle's: bench_data.hpp).
add_library(panoview_bench_support STATIC bandwidth.cpp bench_data.cpp)
target_link_libraries(panoview_bench_support PUBLIC benchmark::benchmark panoview::core PRIVATE panoview::io panoview::net)
target_compile_definitions(panoview_bench_support PRIVATE
  PANOVIEW_BENCH_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_BENCH_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_BENCH_PROFILE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/profiles")

# The compositor's benchmarks keep only the shared libraries they call (--as-needed: io's
# imgcodecs and its GDAL world are linked but unused), so scripts/gpu-bundle.sh can carry
# them with their libraries to a GPU machine; a test checks the list (tests/CMakeLists.txt).
add_executable(panoview_bench bench_renderer.cpp cpu_peer.cpp)
target_link_libraries(panoview_bench PRIVATE panoview::renderer panoview::io panoview_bench_support
  OpenCV::core OpenCV::imgproc)

add_executable(panoview_bench_net bench_net.cpp)
target_link_libraries(panoview_bench_net PRIVATE panoview::net panoview::io panoview_bench_support)

add_executable(panoview_bench_memory bench_memory.cpp)
target_link_libraries(panoview_bench_memory PRIVATE panoview::renderer panoview::io panoview_bench_support)

foreach(_bench panoview_bench panoview_bench_net panoview_bench_memory)
  target_link_options(${_bench} PRIVATE LINKER:--as-needed)
endforeach()

# The simulated robot's camera, apart: the robot side needs assimp and OpenCV's video.
add_executable(panoview_bench_sim bench_sim.cpp)
target_link_libraries(panoview_bench_sim PRIVATE panoview::sim panoview::io panoview_bench_support)
