#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "panoview/renderer/cpu/atlas_coverage.hpp"
#include "panoview/core/error.hpp"
#include "test_frames.hpp"

using namespace panoview;
using namespace panoview::renderer;

TEST(AtlasCoverage, MarksWhatASpliceTouchedAndLooksOneCellFurther) {
    AtlasCoverage c({4096, 2048});  // 1 degree cells: 11.4 texels each way
    EXPECT_TRUE(c.empty());
    EXPECT_FALSE(c.any(0, 1, 0, 1));
    // Texels 2048..2059 x 1024..1030: the cell at lon 0 (u 0.5), lat 0 (v 0.5).
    c.mark({2048, 1024, 12, 7});
    EXPECT_FALSE(c.empty());
    EXPECT_TRUE(c.any(0.5, 0.5005, 0.5, 0.5005));
    // A box two cells away sees nothing; one cell away it does (the margin).
    const double cell_u = 1.0 / 360, cell_v = 1.0 / 180;
    EXPECT_FALSE(c.any(0.5 + 3.5 * cell_u, 0.5 + 4 * cell_u, 0.5, 0.5 + cell_v * 0.5));
    EXPECT_TRUE(c.any(0.5 + 1.5 * cell_u, 0.5 + 2 * cell_u, 0.5, 0.5 + cell_v * 0.5));
    EXPECT_FALSE(c.any(0.5, 0.5 + cell_u, 0.5 + 3.5 * cell_v, 0.6));
    // High above: nothing there.
    EXPECT_FALSE(c.any(0.0, 1.0, 0.0, 0.2));
    c.clear();
    EXPECT_FALSE(c.any(0, 1, 0, 1));
    c.mark_all();
    EXPECT_TRUE(c.any(0.1, 0.1, 0.05, 0.05));
}

TEST(AtlasCoverage, WrapsAcrossTheSeamAndRefusesToRuleOutNan) {
    AtlasCoverage c({2048, 1024});
    c.mark({0, 500, 4, 4});  // just right of the seam (u = 0)
    EXPECT_TRUE(c.any(0.999, 1.0005, 0.49, 0.495));  // unwrapped past 1
    EXPECT_TRUE(c.any(-0.001, 0.0001, 0.49, 0.495));  // unwrapped below 0
    EXPECT_FALSE(c.any(0.4, 0.45, 0.49, 0.495));
    EXPECT_TRUE(c.any(0.2, 1.3, 0.49, 0.495));  // a whole turn: every column
    EXPECT_TRUE(c.any(std::nan(""), 0.5, 0.4, 0.5));
    EXPECT_THROW(AtlasCoverage({0, 10}), panoview::Error);
    EXPECT_THROW(AtlasCoverage({10, 10}, 0, 1), panoview::Error);
}

// Cells marked as fully inside a frame: every texel of them (checked one by one) is seen
// at least the inset inside the image, so a splice wrote it at full weight; and most cells
// well inside are marked. all() asks for every cell of a box and its margin.
TEST(AtlasCoverage, InsideCellsHoldOnlyTexelsWellInsideTheImage) {
    const AtlasSize atlas{4096, 2048};
    const CameraModel cam = test::icub_camera(0, true);
    const CameraIntrinsics& K = cam.intrinsics;
    const double radius = 3.0, r2_limit = 2.0, inset = 12.0;
    for (const YprDeg head : {YprDeg{20, 10, 0}, YprDeg{-170, -25, 15}, YprDeg{0, 80, 0}}) {
        const PlacedCamera pc = place_camera(cam, head);
        AtlasCoverage c(atlas);
        for (const TexelRect& r : atlas_footprint(atlas, pc, radius)) c.mark_inside(pc, radius, r2_limit, inset, r);
        auto edge_at = [&](double tx, double ty) {
            const auto px = camera_pixel_for_direction(pc, atlas_direction_from_pixel(atlas, {tx, ty}), radius, r2_limit);
            return px ? image_edge_distance(K, *px) : -1e9;
        };
        const double cw = atlas.width / 360.0, ch = atlas.height / 180.0;
        int marked = 0, deep = 0, deep_marked = 0;
        for (int y = 0; y < 180; ++y)
            for (int x = 0; x < 360; ++x) {
                // Texel centres of the cell (continuous coordinates, centres at +0.5).
                double least = 1e9;
                for (int ty = int(std::floor(y * ch)); ty < int(std::ceil((y + 1) * ch)); ++ty)
                    for (int tx = int(std::floor(x * cw)); tx < int(std::ceil((x + 1) * cw)); ++tx)
                        least = std::min(least, edge_at(tx + 0.5, ty + 0.5));
                if (c.marked(x, y)) {
                    ++marked;
                    ASSERT_GE(least, inset) << "cell " << x << " " << y << " head " << head.yaw << " " << head.pitch;
                }
                if (least >= inset + 30) ++deep, deep_marked += c.marked(x, y);
            }
        EXPECT_GT(marked, 500) << head.yaw << " " << head.pitch;
        EXPECT_GT(deep_marked, 0.9 * deep) << head.yaw << " " << head.pitch;
        // A box of one marked cell counts as covered only with its neighbours marked too.
        for (int y = 1; y < 179; ++y)
            for (int x = 0; x < 360; ++x) {
                bool nine = true;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) nine = nine && c.marked((x + dx + 360) % 360, y + dy);
                const double u = (x + 0.5) / 360, v = (y + 0.5) / 180;
                ASSERT_EQ(c.all(u, u, v, v), nine) << x << " " << y;
            }
    }
    AtlasCoverage c(atlas);
    EXPECT_FALSE(c.all(0.4, 0.6, 0.4, 0.6));
    c.mark_all();
    EXPECT_TRUE(c.all(0.4, 0.6, 0.4, 0.6));
    EXPECT_TRUE(c.all(0.9, 1.2, 0.0, 1.0));  // across the seam, to the poles
    EXPECT_FALSE(c.all(std::nan(""), 0.6, 0.4, 0.6));  // cannot vouch for NaN
}
