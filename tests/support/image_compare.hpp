#pragma once
// Image comparison with per-test tolerances and a diff artefact (after Magnum's
// CompareImageToFile): on failure the actual image and an amplified difference are
// written next to the test output, and the message says where.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "panoview/core/image.hpp"

namespace panoview::test {

struct Tolerance {
    int max_abs = 0;          ///< largest per-channel difference allowed (0..255)
    double max_mean = 0.0;    ///< mean per-channel difference allowed
    double min_psnr_db = 0.0; ///< PSNR over RGB must be at least this (0 = not checked)
};

struct ImageDiff {
    int max_abs = 0;
    double mean = 0;
    double psnr_db = 0;  ///< +inf when identical
    bool size_mismatch = false;
};

/// Compare RGB channels (alpha ignored). Optional mask: only pixels where mask != 0 count.
ImageDiff compare_rgb(const Image& a, const Image& b, const Image* mask = nullptr);
double psnr_db(const Image& a, const Image& b, const Image* mask = nullptr);
/// Convert any panoview Image to Rgba8.
Image to_rgba(const Image& img);

/// Compare against golden_images/NAME.png. With PANOVIEW_UPDATE_GOLDENS=1 in the
/// environment the golden is (re)written instead and the test is marked skipped-as-updated.
::testing::AssertionResult matches_golden(const Image& actual, const std::string& name, const Tolerance& tol);

std::filesystem::path test_output_dir(const std::string& sub = "");

}  // namespace panoview::test
