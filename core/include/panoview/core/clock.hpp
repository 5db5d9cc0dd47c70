#pragma once
// Times are integer nanoseconds (suffix _ns) on a monotonic clock; see docs/conventions.md.
#include <chrono>
#include <cstdint>

namespace panoview {

using TimeNs = std::int64_t;

inline TimeNs monotonic_now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

constexpr TimeNs ms_to_ns(double ms) { return static_cast<TimeNs>(ms * 1e6); }
constexpr double ns_to_ms(TimeNs ns) { return static_cast<double>(ns) * 1e-6; }

}  // namespace panoview
