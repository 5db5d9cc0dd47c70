# The thin GL layer: the only target that sees EGL/GL headers (epoxy stays PRIVATE).
add_library(panoview_gl STATIC
  src/egl_context.cpp
  src/gl_objects.cpp
  src/shader_compiler.cpp
  src/file_watcher.cpp
  src/window.cpp src/window_native.cpp)
add_library(panoview::gl ALIAS panoview_gl)
target_include_directories(panoview_gl PUBLIC include)
find_package(X11 REQUIRED)  # the window's native objects (window_native.cpp)
target_link_libraries(panoview_gl PUBLIC panoview::core
  PRIVATE PkgConfig::EPOXY PkgConfig::GLFW X11::X11 panoview::shaderc spdlog::spdlog)
