#include <gtest/gtest.h>

#include <fstream>

#include "image_compare.hpp"
#include "panoview/core/error.hpp"
#include "panoview/io/frame_index.hpp"
#include "expect_error.hpp"

using namespace panoview;
namespace fs = std::filesystem;

namespace {

fs::path write_index(const std::string& name, const std::string& text) {
    const fs::path p = test::test_output_dir("io/index") / name;
    std::ofstream(p) << text;
    return p;
}

std::string error_of(const fs::path& p) {
    return test::error_message([&] { io::read_frame_index(p); });
}

const std::string kHeader = "eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image\n";

}  // namespace

TEST(FrameIndex, ParsesRowsInAnyColumnOrder) {
    const fs::path p = write_index("ok.csv",
                                   "# a comment\n"
                                   "image,eye,yaw_deg,pitch_deg,roll_deg,capture_time_ns\n"
                                   "\n"
                                   "frames/l0.png,left,10.5,-3,0,1000\n"
                                   "frames/r0.png,right,10.5,-3,0.25,1000\n"
                                   "/abs/l1.png,left,11,-3,0,34333333\n");
    const auto r = io::read_frame_index(p);
    ASSERT_EQ(r.size(), 3u);
    EXPECT_EQ(r[0].stamp.eye, Eye::Left);
    EXPECT_EQ(r[0].stamp.capture_time_ns, 1000);
    EXPECT_DOUBLE_EQ(r[0].stamp.head.yaw, 10.5);
    EXPECT_DOUBLE_EQ(r[1].stamp.head.roll, 0.25);
    EXPECT_EQ(r[0].image, p.parent_path() / "frames/l0.png");
    EXPECT_EQ(r[2].image, fs::path("/abs/l1.png"));
    EXPECT_EQ(r[2].stamp.sequence, 1u);  // per-eye sequence numbers
    EXPECT_EQ(r[1].line, 5);
}

TEST(FrameIndex, ErrorsNameFileAndLine) {
    struct Case {
        std::string body, expect;
    };
    const std::vector<Case> cases{
        {kHeader + "left,1000,0,0,0,a.png\nleft,1000,nan,0,0,b.png\n", ":3: yaw_deg is NaN or inf"},
        {kHeader + "middle,1000,0,0,0,a.png\n", ":2: eye 'middle' must be left or right"},
        {kHeader + "left,1000,0,0,a.png\n", ":2: has 5 columns, the header has 6"},
        {kHeader + "left,1000,0,95,0,a.png\n", ":2: pitch_deg 95 is outside [-90, 90]"},
        {kHeader + "left,-5,0,0,0,a.png\n", ":2: capture_time_ns '-5' is not a non-negative integer"},
        {kHeader + "left,1000,zero,0,0,a.png\n", ":2: yaw_deg 'zero' is not a number"},
        {kHeader + "left,1000,0,0,0,\n", ":2: image path is empty"},
        {"eye,time,yaw_deg,pitch_deg,roll_deg,image\n", ":1: header lacks column 'capture_time_ns'"},
    };
    int i = 0;
    for (const auto& c : cases) {
        const fs::path p = write_index("bad" + std::to_string(i++) + ".csv", c.body);
        const std::string err = error_of(p);
        EXPECT_NE(err.find(p.string() + c.expect), std::string::npos) << "got: " << err;
    }
    EXPECT_NE(error_of(write_index("empty.csv", "# nothing\n")).find("empty"), std::string::npos);
    EXPECT_NE(error_of("/nonexistent/index.csv").find("cannot open"), std::string::npos);
}

TEST(FrameIndex, LimitsAreConfigurable) {
    const fs::path p = write_index("limits.csv", kHeader + "left,1000,50,0,0,a.png\n");
    HeadLimits icub;
    icub.yaw_min = -45;
    icub.yaw_max = 45;
    EXPECT_THROW(io::read_frame_index(p, icub), Error);
    EXPECT_NO_THROW(io::read_frame_index(p));
}

TEST(FrameIndex, WriteThenReadIsIdentity) {
    std::vector<io::FrameRecord> recs(2);
    const fs::path dir = test::test_output_dir("io/index");
    recs[0].stamp = {Eye::Left, 0, 123456789012345, {1.25, -2.5, 0.125}};
    recs[0].image = dir / "f/a.png";
    recs[1].stamp = {Eye::Right, 0, 123456789012345, {1.25, -2.5, 0.125}};
    recs[1].image = dir / "f/b.png";
    io::write_frame_index(dir / "rt.csv", recs);
    const auto back = io::read_frame_index(dir / "rt.csv");
    ASSERT_EQ(back.size(), 2u);
    EXPECT_EQ(back[1].stamp.capture_time_ns, 123456789012345);
    EXPECT_DOUBLE_EQ(back[0].stamp.head.pitch, -2.5);
    EXPECT_EQ(back[1].image, recs[1].image);
}
