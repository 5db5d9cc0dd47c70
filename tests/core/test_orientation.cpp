#include <cmath>
#include <gtest/gtest.h>

#include <random>

#include "panoview/core/series.hpp"
#include "panoview/core/orientation.hpp"

using namespace panoview;

namespace {
void expect_vec(const Vec3& a, const Vec3& b, double tol = 1e-12) {
    EXPECT_NEAR(a.x(), b.x(), tol);
    EXPECT_NEAR(a.y(), b.y(), tol);
    EXPECT_NEAR(a.z(), b.z(), tol);
}
}  // namespace

// docs/frames.md: x forward, y left, z up; yaw > 0 turns left, pitch > 0 looks up.
TEST(Orientation, YawPositiveTurnsLeft) {
    expect_vec(rotation_from_ypr({90, 0, 0}) * Vec3::UnitX(), Vec3::UnitY());
}

TEST(Orientation, PitchPositiveLooksUp) {
    expect_vec(rotation_from_ypr({0, 90, 0}) * Vec3::UnitX(), Vec3::UnitZ());
    const Vec3 d = rotation_from_ypr({0, 30, 0}) * Vec3::UnitX();
    EXPECT_NEAR(rad_to_deg(std::asin(d.z())), 30.0, 1e-12);
}

TEST(Orientation, RollIsAboutTheForwardAxis) {
    const Mat3 R = rotation_from_ypr({0, 0, 90});
    expect_vec(R * Vec3::UnitX(), Vec3::UnitX());
    expect_vec(R * Vec3::UnitY(), Vec3::UnitZ());  // left ear goes up: right-handed about x
}

TEST(Orientation, OrderIsYawThenPitchThenRoll) {
    // R = Rz(yaw) Ry(-pitch) Rx(roll): the forward axis first pitches up, then yaws.
    const Vec3 d = rotation_from_ypr({90, 45, 0}) * Vec3::UnitX();
    expect_vec(d, Vec3(0, std::sqrt(0.5), std::sqrt(0.5)));
}

TEST(Orientation, RoundTripThroughMatrix) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> yaw(-179, 179), pitch(-89, 89), roll(-179, 179);
    for (int i = 0; i < 1000; ++i) {
        const YprDeg a{yaw(rng), pitch(rng), roll(rng)};
        const YprDeg b = ypr_from_rotation(rotation_from_ypr(a));
        EXPECT_NEAR(a.yaw, b.yaw, 1e-9);
        EXPECT_NEAR(a.pitch, b.pitch, 1e-9);
        EXPECT_NEAR(a.roll, b.roll, 1e-9);
    }
}

TEST(Orientation, OpenCvCameraAxes) {
    // OpenCV: x right, y down, z forward.
    expect_vec(T_cv_rep() * Vec3::UnitX(), Vec3::UnitZ());
    expect_vec(T_cv_rep() * Vec3::UnitY(), -Vec3::UnitX());
    expect_vec(T_cv_rep() * Vec3::UnitZ(), -Vec3::UnitY());
}

TEST(Orientation, LonLatRoundTrip) {
    for (double lon = -179; lon <= 180; lon += 7.3)
        for (double lat = -89; lat <= 89; lat += 4.1) {
            const Vec2 ll = lon_lat_from_direction(direction_from_lon_lat(deg_to_rad(lon), deg_to_rad(lat)));
            EXPECT_NEAR(rad_to_deg(ll.x()), lon, 1e-9);
            EXPECT_NEAR(rad_to_deg(ll.y()), lat, 1e-9);
        }
    EXPECT_NEAR(rad_to_deg(lon_lat_from_direction(Vec3::UnitY()).x()), 90.0, 1e-12);  // left is +lon
}

TEST(Orientation, NonFiniteIsDetected) {
    EXPECT_FALSE((YprDeg{std::nan(""), 0, 0}.is_finite()));
    EXPECT_FALSE((YprDeg{0, INFINITY, 0}.is_finite()));
    EXPECT_TRUE((YprDeg{1, 2, 3}.is_finite()));
}

// The one distribution type (link stats, latency log): mean and maximum over every value,
// percentiles over the newest window, non-finite values ignored.
TEST(Series, SummariesOverAllAndOverTheWindow) {
    panoview::Series s(10);
    EXPECT_EQ(s.summary().count, 0u);
    EXPECT_EQ(s.recent_median(), -1);
    for (int i = 1; i <= 100; ++i) s.add(i);
    s.add(std::nan(""));
    const auto x = s.summary();
    EXPECT_EQ(x.count, 100u);
    EXPECT_DOUBLE_EQ(x.mean, 50.5);
    EXPECT_DOUBLE_EQ(x.max, 100);
    EXPECT_DOUBLE_EQ(x.p50, 96);   // the newest ten: 91..100
    EXPECT_DOUBLE_EQ(x.p95, 100);
    EXPECT_DOUBLE_EQ(s.recent_median(3), 99);
}
