#include <gtest/gtest.h>

#include "panoview/core/log_limiter.hpp"

using namespace panoview;

// One message per kind per interval; the next one that goes says how many were held back;
// kinds are limited apart.
TEST(LogLimiter, OnePerKindPerIntervalCountingTheRest) {
    LogLimiter l(1000);
    std::uint64_t held = 99;
    EXPECT_TRUE(l.admit("a", 0, &held));
    EXPECT_EQ(held, 0u);
    EXPECT_FALSE(l.admit("a", 10, &held));
    EXPECT_FALSE(l.admit("a", 999, &held));
    EXPECT_TRUE(l.admit("b", 500, &held));
    EXPECT_EQ(held, 0u);
    EXPECT_TRUE(l.admit("a", 1000, &held));
    EXPECT_EQ(held, 2u);
    EXPECT_FALSE(l.admit("a", 1500, &held));
    EXPECT_TRUE(l.admit("a", 5000, &held));
    EXPECT_EQ(held, 1u);
}
