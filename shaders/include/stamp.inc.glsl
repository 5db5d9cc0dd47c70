// Capture times are 64-bit nanoseconds, stored as (lo, hi) 32-bit halves.
#ifndef STAMP_INC_GLSL
#define STAMP_INC_GLSL

bool stamp_less(uvec2 a, uvec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }

// a - b in seconds (a >= b assumed; clamps at 0).
float stamp_seconds_between(uvec2 a, uvec2 b) {
    if (stamp_less(a, b)) return 0.0;
    uint borrow;
    uint lo = usubBorrow(a.x, b.x, borrow);
    uint hi = a.y - b.y - borrow;
    return float(hi) * 4.294967296 + float(lo) * 1e-9;
}

#endif
