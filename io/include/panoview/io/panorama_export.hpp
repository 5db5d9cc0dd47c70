#pragma once
// Exported reconstructions (docs/recording.md, "Export"): each eye's atlas as a PNG with a
// JSON side file (projection, angular extent, coverage, per-texel age as a 16-bit PNG),
// and a stereo panorama in the top-bottom equirectangular layout 360° players read.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview::io {

struct AtlasExport {
    Image rgba;                          ///< top row first; alpha = coverage (0 = never seen)
    std::vector<std::uint32_t> stamps;   ///< per texel: capture time ns as (lo, hi); 0 = never
};

struct ExportResult {
    std::array<double, 2> coverage{0, 0};  ///< fraction of the sphere's texels seen, per eye
    std::vector<std::filesystem::path> files;
};

/// `reference_ns`: "now" for the ages (the newest capture, usually). Throws
/// panoview::Error naming the file that could not be written.
ExportResult export_panorama(const std::filesystem::path& dir, const std::array<AtlasExport, 2>& eyes,
                             TimeNs reference_ns, double sphere_radius_m, int jpeg_quality = 92);

/// The stereo panorama: left eye on top, right below (W x 2H), RGB.
Image top_bottom_stereo(const Image& left_rgba, const Image& right_rgba);

/// JPEG bytes with an XMP packet (Google's GPano equirectangular panorama description)
/// inserted after SOI, so 360° viewers open it as a sphere.
std::vector<std::uint8_t> jpeg_with_gpano_xmp(const std::vector<std::uint8_t>& jpeg, int full_width, int full_height,
                                              bool stereo_top_bottom);

}  // namespace panoview::io
