#include <gtest/gtest.h>

#include <cmath>

#include "panoview/core/atlas_coverage.hpp"
#include "panoview/core/error.hpp"

using namespace panoview;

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
