#pragma once
// Synthetic inputs with known content for analytic tests.
#include <array>
#include <optional>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::test {

/// iCub-like eye: 640x480, 60 deg HFOV, 68 mm baseline, offset from the neck centre.
CameraModel icub_camera(int eye, bool with_distortion);

/// Smooth random texture (features of several pixels) that survives two bilinear
/// resamplings: the input for PSNR round trips. Deterministic for a seed.
Image smooth_texture(int w, int h, unsigned seed);

/// Black frame with a Gaussian blob (sigma px) centred at `centre` (OpenCV pixel coords).
Image marker_frame(int w, int h, const Vec2& centre, double sigma, std::uint8_t value = 255);

/// Intensity-weighted centroid of channel `c` above `threshold` inside [x0,x1)x[y0,y1),
/// in OpenCV pixel coordinates (pixel centres at integers). nullopt if nothing is above.
std::optional<Vec2> centroid(const Image& img, int c, int threshold, int x0 = 0, int y0 = 0, int x1 = -1,
                             int y1 = -1);

/// Both eyes' frames of one sequence number, for tests of sources whose cameras are
/// synchronised (the simulator, a video pair). Frames without a partner are left out.
struct EyePair {
    std::array<StampedFrame, 2> eyes;
};
std::vector<EyePair> pairs_by_sequence(const std::vector<StampedFrame>& frames);

}  // namespace panoview::test
