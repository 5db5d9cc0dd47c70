# The network: protocol (pure), reassembly, JPEG, clock sync, link emulation, and the two
# endpoints over real sockets. Depends on core only (not on the renderer).
find_package(Threads REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
add_library(panoview_net STATIC
  src/protocol.cpp
  src/reassembly.cpp
  src/jpeg_codec.cpp
  src/clock_sync.cpp
  src/link_emulator.cpp
  src/stats.cpp
  src/robot_endpoint.cpp
  src/operator_endpoint.cpp)
add_library(panoview::net ALIAS panoview_net)
target_include_directories(panoview_net PUBLIC include)
# Standalone Asio (Debian's libasio-dev), header-only.
target_compile_definitions(panoview_net PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
target_link_libraries(panoview_net PUBLIC panoview::core PRIVATE PkgConfig::TURBOJPEG spdlog::spdlog Threads::Threads)
add_subdirectory(yarp)
