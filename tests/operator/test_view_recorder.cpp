// Recording the displayed pictures off the display thread.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "expect_error.hpp"
#include "image_compare.hpp"
#include "panoview/operator/view_recorder.hpp"

using namespace panoview;

// The recorder writes on its own thread; an unwritable place is a clear error up front,
// a write failing later stops the recording without stopping anything else.
TEST(ViewRecorder, WritesOffThreadAndSurvivesFailures) {
    const auto dir = test::test_output_dir("operator") / "recorder";
    std::filesystem::remove_all(dir);
    op::ViewRecorder::Options o;
    o.png_dir = dir;
    o.width = 32;
    o.height = 16;
    {
        op::ViewRecorder rec(o);
        for (int i = 0; i < 3; ++i) rec.add(i, Image(32, 16, PixelFormat::Rgba8));
        rec.add(9, Image(8, 8, PixelFormat::Rgba8));  // the wrong size: dropped, counted
        EXPECT_EQ(rec.dropped(), 1u);
    }
    EXPECT_TRUE(std::filesystem::exists(dir / "view_000002.png"));
    o.video = "/nonexistent/dir/hmd.avi";
    EXPECT_TRUE(test::fails_with([&] { op::ViewRecorder bad(o); }, "/nonexistent/dir/hmd.avi"));
    o.video.clear();
    o.png_dir = dir / "gone";
    op::ViewRecorder rec(o);
    std::filesystem::remove_all(o.png_dir);  // the disk goes away mid-run
    std::filesystem::path blocker = o.png_dir;
    std::ofstream(blocker) << "a file where the directory was";
    rec.add(0, Image(32, 16, PixelFormat::Rgba8));
    for (int i = 0; i < 200 && rec.error().empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    EXPECT_NE(rec.error().find("cannot write"), std::string::npos) << rec.error();
    rec.add(1, Image(32, 16, PixelFormat::Rgba8));  // ignored now, no crash
}
