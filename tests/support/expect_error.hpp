#pragma once
// Bad input must fail with a clear message naming what was wrong (docs/conventions.md):
// these check both that it fails and what its message says.
#include <gtest/gtest.h>

#include <string>

#include "panoview/core/error.hpp"

namespace panoview::test {

/// What the panoview::Error (or E) thrown by f() says; empty when f() returns normally.
template <typename E = Error, typename F>
std::string error_message(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    return {};
}

/// Success when f() throws a panoview::Error (or E) whose message contains `part`:
/// EXPECT_TRUE(test::fails_with([&] { load(p); }, "left.yaml"));
template <typename E = Error, typename F>
::testing::AssertionResult fails_with(F&& f, const std::string& part) {
    try {
        f();
    } catch (const E& e) {
        const std::string m = e.what();
        if (m.find(part) != std::string::npos) return ::testing::AssertionSuccess();
        return ::testing::AssertionFailure() << "the error \"" << m << "\" does not mention \"" << part << "\"";
    }
    return ::testing::AssertionFailure() << "no error (expected one mentioning \"" << part << "\")";
}

}  // namespace panoview::test
