# The network: protocol (pure), reassembly, JPEG, clock sync, link emulation, and the two
# endpoints over real sockets. Depends on core only (not on the renderer).
find_package(Threads REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
pkg_check_modules(CM256CC REQUIRED IMPORTED_TARGET libcm256cc)
add_library(panoview_net STATIC
  src/protocol.cpp
  src/reassembly.cpp
  src/fec.cpp
  src/jpeg_codec.cpp
  src/depth_codec.cpp
  src/clock_sync.cpp
  src/link_emulator.cpp
  src/rate_control.cpp
  src/quality_control.cpp
  src/fec_control.cpp
  src/stats.cpp
  src/robot_endpoint.cpp
  src/operator_endpoint.cpp)
add_library(panoview::net ALIAS panoview_net)
# cm256cc's header lays out its GF(256) tables with the SIMD type the library was built
# with, and says which only through a define: Debian builds it with SSSE3 on amd64 and NEON
# on arm64, so the one file that includes it must say the same.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|i.86")
  set_source_files_properties(src/fec.cpp PROPERTIES COMPILE_DEFINITIONS USE_SSSE3 COMPILE_OPTIONS -mssse3)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "aarch64|arm")
  set_source_files_properties(src/fec.cpp PROPERTIES COMPILE_DEFINITIONS USE_NEON)
endif()
target_include_directories(panoview_net PUBLIC include)
# Standalone Asio (Debian's libasio-dev), header-only.
target_compile_definitions(panoview_net PRIVATE ASIO_STANDALONE ASIO_NO_DEPRECATED)
find_package(ZLIB REQUIRED)
target_link_libraries(panoview_net PUBLIC panoview::core PRIVATE PkgConfig::TURBOJPEG PkgConfig::CM256CC ZLIB::ZLIB spdlog::spdlog Threads::Threads)
