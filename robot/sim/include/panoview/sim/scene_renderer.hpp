#pragma once
// What the simulated eye cameras see: the scene rendered with depth through each camera's
// pinhole (2x supersampled, mip-mapped textures), then warped through the camera's own
// OpenCV distortion with a lookup table baked by core's unproject_pixel.
#include <array>
#include <filesystem>
#include <memory>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/image.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/robot/scene.hpp"

namespace panoview::sim {

/// The scene pass's uniform block (shaders/scene.vert.glsl), std140.
struct SceneViewBlock {
    float clip_from_world[16];  ///< column-major mat4
};
static_assert(sizeof(SceneViewBlock) == 64, "SceneViewBlock must match std140");

class SceneRenderer {
public:
    /// Needs a current GL context. `distort`: apply each camera's lens distortion (so the
    /// operator's undistortion is exercised); otherwise an ideal pinhole image.
    SceneRenderer(const robot::Scene& scene, const std::array<CameraModel, 2>& cameras,
                  const std::filesystem::path& shader_dir, bool distort = true, int supersample = 2);
    ~SceneRenderer();
    /// The image of camera `eye` with the head at `head` (neck centre at the world origin).
    Image render(int eye, const YprDeg& head);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::sim
