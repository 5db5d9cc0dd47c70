# Benchmarks (Google Benchmark). Speed is measured here and written down in
# docs/performance.md with the machine and GL renderer, never asserted by a test.
find_package(benchmark REQUIRED)
# The copy bandwidth every stage is read against, shared by the benchmark binaries.
add_library(panoview_bench_support STATIC bandwidth.cpp)
target_link_libraries(panoview_bench_support PUBLIC benchmark::benchmark)

add_executable(panoview_bench bench_renderer.cpp cpu_peer.cpp)
target_link_libraries(panoview_bench PRIVATE panoview::renderer panoview::io panoview::sim panoview_bench_support
  OpenCV::core OpenCV::imgproc)
target_compile_definitions(panoview_bench PRIVATE
  PANOVIEW_BENCH_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_BENCH_ASSET_DIR="${PANOVIEW_ASSET_DIR}"
  PANOVIEW_BENCH_PROFILE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/profiles")

add_executable(panoview_bench_net bench_net.cpp)
target_link_libraries(panoview_bench_net PRIVATE panoview::net panoview::io panoview_bench_support)
target_compile_definitions(panoview_bench_net PRIVATE PANOVIEW_BENCH_ASSET_DIR="${PANOVIEW_ASSET_DIR}")

add_executable(panoview_bench_memory bench_memory.cpp)
target_link_libraries(panoview_bench_memory PRIVATE panoview::renderer panoview::io)
target_compile_definitions(panoview_bench_memory PRIVATE
  PANOVIEW_BENCH_SHADER_DIR="${PANOVIEW_SHADER_DIR}"
  PANOVIEW_BENCH_ASSET_DIR="${PANOVIEW_ASSET_DIR}")
