#pragma once
// What the simulated eye cameras see: the scene rendered with depth through each camera's
// pinhole (2x supersampled, mip-mapped textures), then warped through the camera's own
// OpenCV distortion with a lookup table baked by core's unproject_pixel.
#include <array>
#include <filesystem>
#include <memory>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/depth.hpp"
#include "panoview/core/image.hpp"
#include "panoview/gl/gl.hpp"
#include "panoview/gl/shader_compiler.hpp"
#include "panoview/robot/scene.hpp"

namespace panoview::sim {

/// The scene pass's uniform block (shaders/scene.vert.glsl), std140.
struct SceneViewBlock {
    float clip_from_world[16];  ///< column-major mat4
    float camera_centre[4];     ///< world, metres (the range's origin)
};
static_assert(sizeof(SceneViewBlock) == 80, "SceneViewBlock must match std140");

class SceneRenderer {
public:
    /// Needs a current GL context. `distort`: apply each camera's lens distortion (so the
    /// operator's undistortion is exercised); otherwise an ideal pinhole image.
    /// `range`: also render each pixel's true range (render's range_out).
    SceneRenderer(const robot::Scene& scene, const std::array<CameraModel, 2>& cameras,
                  const std::filesystem::path& shader_dir, bool distort = true, int supersample = 2, bool range = false);
    ~SceneRenderer();
    /// The image of camera `eye` with the head at `head` (neck centre at the world origin).
    /// With range rendering on and `range_out` given: the true range image too, at the
    /// image's size divided by `range_downscale` (1, 2 or 4; each pixel the nearest range of
    /// the image pixels it covers: a surface seen in any of them), where nothing is seen
    /// (the background) unknown.
    Image render(int eye, const YprDeg& head, DepthImage* range_out = nullptr, int range_downscale = 2);
    bool renders_range() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::sim
