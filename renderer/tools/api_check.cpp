// Compiled with only core's and the renderer's own include paths (renderer/CMakeLists.txt):
// if the public header reached for a GL, shaderc or file-watcher type, this would not build.
#include "panoview/renderer/panorama_renderer.hpp"

namespace panoview::renderer {
// Uses a little of the API, so the header is really parsed as a user would.
[[maybe_unused]] static RendererStats api_check(PanoramaRenderer& r) {
    r.render(ViewParams{});
    return r.stats();
}
}  // namespace panoview::renderer
