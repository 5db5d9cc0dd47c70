#include "panoview/renderer/cpu/lens_grid.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "panoview/core/error.hpp"

namespace panoview::renderer {
namespace {

// The per-frame evaluation runs for every grid sample of both eyes in the display loop:
// float, no allocation, the same steps as shaders/stereo.frag.glsl (world_ray,
// sphere_direction, atlas_uv).
struct View {
    float m[9];  // R_world_view, column-major
    float o[3];
    float o2_minus_r2 = 0;
    bool sphere = false;
};

View make_view(const Mat3& R, const Vec3& origin, double radius_m) {
    View v;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) v.m[c * 3 + r] = float(R(r, c));
    for (int i = 0; i < 3; ++i) v.o[i] = float(origin[i]);
    v.sphere = radius_m > 0;
    v.o2_minus_r2 = float(origin.squaredNorm() - radius_m * radius_m);
    return v;
}

// atan2 for the grid, about 4x cheaper than libm's atan2f and within 2e-7 rad of it
// (1e-4 texel on an 8192-wide atlas): reduction to |t| <= tan(pi/8), then the classic
// degree-9 odd minimax polynomial for atan on that interval.
inline float grid_atan2(float y, float x) {
    const float ax = std::abs(x), ay = std::abs(y);
    const float hi = std::max(ax, ay), lo = std::min(ax, ay);
    float t = hi > 0 ? lo / hi : 0.0f;  // [0, 1]
    float base = 0;
    if (t > 0.41421356f) {  // atan(t) = pi/4 + atan((t - 1) / (t + 1))
        t = (t - 1.0f) / (t + 1.0f);
        base = float(kPi / 4);
    }
    const float z = t * t;
    float r = base + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                       3.33329491539e-1f) * z * t + t);
    if (ay > ax) r = float(kPi / 2) - r;
    if (x < 0) r = float(kPi) - r;
    return y < 0 ? -r : r;
}

// The ray's direction from the panorama sphere's centre (unit; through the sphere point
// the ray meets when the sphere is finite).
inline void dir_of(const View& v, const float* ray, float* d) {
    float x = v.m[0] * ray[0] + v.m[3] * ray[1] + v.m[6] * ray[2];
    float y = v.m[1] * ray[0] + v.m[4] * ray[1] + v.m[7] * ray[2];
    float z = v.m[2] * ray[0] + v.m[5] * ray[1] + v.m[8] * ray[2];
    float n = 1.0f / std::sqrt(x * x + y * y + z * z);
    x *= n, y *= n, z *= n;
    if (v.sphere) {
        const float b = v.o[0] * x + v.o[1] * y + v.o[2] * z;
        const float s = -b + std::sqrt(std::max(0.0f, b * b - v.o2_minus_r2));
        x = v.o[0] + s * x, y = v.o[1] + s * y, z = v.o[2] + s * z;
        n = 1.0f / std::sqrt(x * x + y * y + z * z);
        x *= n, y *= n, z *= n;
    }
    d[0] = x, d[1] = y, d[2] = z;
}

inline void uv_from_dir(const float* d, float* uv) {
    constexpr float kInv2Pi = float(0.5 / kPi), kInvPi = float(1.0 / kPi);
    uv[0] = 0.5f - grid_atan2(d[1], d[0]) * kInv2Pi;
    uv[1] = 0.5f - grid_atan2(d[2], std::sqrt(d[0] * d[0] + d[1] * d[1])) * kInvPi;
}

inline void uv_of(const View& v, const float* ray, float* uv) {
    float d[3];
    dir_of(v, ray, d);
    uv_from_dir(d, uv);
}

template <class T>
inline T wrap_half(T d) { return d - std::round(d); }

// cos on [-pi/2, pi/2] (a latitude) within 2e-5 for the error estimate's weight, several
// times cheaper than libm's (a block checks up to 81 points).
inline float grid_cos_lat(float x) {
    const float z = x * x;
    return 1.0f + z * (-0.5f + z * (4.16666418e-2f + z * (-1.38873163e-3f + z * 2.44331568e-5f)));
}

// Where a merge needs the quadratic bend, it pays for it in every pixel it did not bend
// before, and saves six triangles (four entries become one). On llvmpipe, the only GL the
// grid is drawn on, a small triangle costs its set-up and binning about 0.2-0.5 us and a
// pixel's bend about 0.5 ns (docs/performance.md): one triangle is worth about 700
// pixels. So a 48 px block over single cells always bends where it must, a 96 px block
// only over at least three bent 48 px ones (on panels that magnify the atlas, as the
// Quest 3's, linear 48 px blocks are common and bending 96 px ones over them was slower).
constexpr int kBendPixelsPerTriangle = 700;

// What an interpolated list entry looks up at (s, t) across it (lens_grid_interpolate):
// c the channel's corners (c00, c10, c01, c11), dev green's bend at the midpoints of the
// block's top, right, bottom and left edges and its diagonal (the midpoint's value less
// the mean of the edge's ends). Linear on the triangles (c00, c10, c11) and
// (c00, c11, c01) for dev = 0; otherwise each triangle's quadratic through its corners
// and edge midpoints, 4 w_i w_j dev_ij over the linear (what lens_grid.vert.glsl hands
// stereo.frag.glsl, rearranged there into interpolated inputs).
template <class T>
inline void block_value(const T (&c)[4][2], const T (&dev)[5][2], T s, T t, T* out) {
    for (int a = 0; a < 2; ++a) {
        if (s >= t) {
            const T wa = 1 - s, wb = s - t, wc = t;
            out[a] = wa * c[0][a] + wb * c[1][a] + wc * c[3][a] +
                     4 * (wa * wb * dev[0][a] + wb * wc * dev[1][a] + wa * wc * dev[4][a]);
        } else {
            const T wa = 1 - t, wb = s, wc = t - s;
            out[a] = wa * c[0][a] + wb * c[3][a] + wc * c[2][a] +
                     4 * (wa * wb * dev[4][a] + wb * wc * dev[2][a] + wa * wc * dev[3][a]);
        }
    }
}

// A block's corners (c00, c10, c01, c11) and its five midpoints (top, right, bottom,
// left, centre) as vertex offsets (a, b) in grid cells, for a span of at least 2.
struct BlockNodes {
    int corner[4][2], mid[5][2], ends[5][2];  // ends: the two corners (indices) of each midpoint's edge
};
inline BlockNodes block_nodes(int span) {
    const int h = span / 2;
    return {{{0, 0}, {span, 0}, {0, span}, {span, span}},
            {{h, 0}, {span, h}, {h, span}, {0, h}, {h, h}},
            {{0, 1}, {1, 3}, {2, 3}, {0, 2}, {0, 3}}};
}

// One channel's values at a block's corners and green's bend at its midpoints, u
// unwrapped from `u_ref` as the shader does. uv_at(a, b, channel) reads a grid vertex.
template <class T, class UvAt>
inline void block_controls(UvAt uv_at, int span, bool quadratic, int channel, T u_ref, T (&c)[4][2], T (&dev)[5][2]) {
    auto read = [&](int a, int b, int ch, T* out) {
        const auto* p = uv_at(a, b, ch);
        out[0] = u_ref + wrap_half(T(p[0]) - u_ref);
        out[1] = T(p[1]);
    };
    const BlockNodes nodes = block_nodes(span);
    for (int q = 0; q < 4; ++q) read(nodes.corner[q][0], nodes.corner[q][1], channel, c[q]);
    for (auto& d : dev) d[0] = d[1] = 0;
    if (!quadratic || span < 2) return;
    T g[4][2], m[2];
    for (int q = 0; q < 4; ++q) read(nodes.corner[q][0], nodes.corner[q][1], 1, g[q]);
    for (int e = 0; e < 5; ++e) {
        read(nodes.mid[e][0], nodes.mid[e][1], 1, m);
        for (int a = 0; a < 2; ++a) dev[e][a] = m[a] - T(0.5) * (g[nodes.ends[e][0]][a] + g[nodes.ends[e][1]][a]);
    }
}

// Angle between an exact coordinate and the midpoint of two vertices' (u unwrapped
// relative to the first vertex as the shader does), in texels at the equator: a step in
// u spans cos(lat) of the angle it spans at the equator, so near the poles, where the
// atlas oversamples, a misplaced u costs correspondingly little.
inline float midpoint_error(const float* a, const float* b, const float* exact, float W, float H) {
    const float mu = a[0] + 0.5f * wrap_half(b[0] - a[0]);
    const float mv = 0.5f * (a[1] + b[1]);
    const float cos_lat = grid_cos_lat((0.5f - exact[1]) * float(kPi));
    const float du = wrap_half(exact[0] - mu) * W * cos_lat, dv = (exact[1] - mv) * H;
    return std::sqrt(du * du + dv * dv);
}

// Angle between an exact direction and the normalised midpoint of two unit directions, in
// texels at the equator (the chord stands for the angle: both are tiny where it matters).
inline float direction_error(const float* a, const float* b, const float* exact, float W) {
    float m[3] = {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
    const float n = 1.0f / std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    const float dx = m[0] * n - exact[0], dy = m[1] * n - exact[1], dz = m[2] * n - exact[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz) * W * float(0.5 / kPi);
}

void bake_ray(const HmdProfile& hmd, Eye eye, const Vec2& px, int channel, float* out) {
    const Vec2 t = lens_tangent(hmd, eye, px, channel);
    out[0] = 1.0f;
    out[1] = float(-t.x());
    out[2] = float(t.y());
}

}  // namespace

LensGrid::LensGrid(const HmdProfile& hmd, Eye eye, int cell_px, int max_merge_level, bool quadratic_blocks)
    : cell_(cell_px), max_level_(max_merge_level), quadratic_(quadratic_blocks) {
    if (cell_px < 4) throw Error("lens grid", "cell size must be at least 4 pixels");
    if (max_merge_level < 0 || max_merge_level > kLensGridMaxMergeLevel)
        throw Error("lens grid", "merge level must be 0.." + std::to_string(kLensGridMaxMergeLevel));
    if (hmd.eye_width_px <= 0 || hmd.eye_height_px <= 0) throw Error("lens grid", "eye viewport is empty");
    const int w = hmd.eye_width_px, h = hmd.eye_height_px;
    cols_ = (w + cell_ - 1) / cell_;
    rows_ = (h + cell_ - 1) / cell_;
    chromatic_ = hmd.has_aberration();
    auto x_of = [&](int i) { return double(std::min(i * cell_, w)); };
    auto y_of = [&](int j) { return double(std::min(j * cell_, h)); };
    const int nv = stride() * (rows_ + 1);
    if (std::int64_t(nv) >= (std::int64_t(1) << kLensGridLevelShift))
        throw Error("lens grid", "too many cells for the cell list's encoding");
    vertex_pos_.resize(2 * nv);
    vertex_rays_.resize(9 * nv);
    for (int j = 0; j <= rows_; ++j)
        for (int i = 0; i <= cols_; ++i) {
            const int k = j * stride() + i;
            const Vec2 px(x_of(i), y_of(j));
            vertex_pos_[2 * k] = float(px.x());
            vertex_pos_[2 * k + 1] = float(px.y());
            for (int c = 0; c < 3; ++c) bake_ray(hmd, eye, px, c, &vertex_rays_[9 * k + 3 * c]);
        }
    centre_rays_.resize(3 * cell_count());
    hmid_rays_.resize(3 * cols_ * (rows_ + 1));
    vmid_rays_.resize(3 * stride() * rows_);
    for (int j = 0; j < rows_; ++j)
        for (int i = 0; i < cols_; ++i)
            bake_ray(hmd, eye, {0.5 * (x_of(i) + x_of(i + 1)), 0.5 * (y_of(j) + y_of(j + 1))}, 1,
                     &centre_rays_[3 * (j * cols_ + i)]);
    for (int j = 0; j <= rows_; ++j)
        for (int i = 0; i < cols_; ++i)
            bake_ray(hmd, eye, {0.5 * (x_of(i) + x_of(i + 1)), y_of(j)}, 1, &hmid_rays_[3 * (j * cols_ + i)]);
    for (int j = 0; j < rows_; ++j)
        for (int i = 0; i <= cols_; ++i)
            bake_ray(hmd, eye, {x_of(i), 0.5 * (y_of(j) + y_of(j + 1))}, 1, &vmid_rays_[3 * (j * stride() + i)]);
}

void LensGrid::update(const Mat3& R_world_view, const Vec3& origin, double radius_m, const AtlasSize& atlas,
                      double max_error_texels, bool interpolate, LensGridFrame& out) const {
    update_vertices(R_world_view, origin, radius_m, out);
    classify(atlas, max_error_texels, interpolate, out);
}

void LensGrid::update_vertices(const Mat3& R_world_view, const Vec3& origin, double radius_m, LensGridFrame& out) const {
    view_R_ = R_world_view;
    view_origin_ = origin;
    view_radius_ = radius_m;
    const View v = make_view(R_world_view, origin, radius_m);
    const int nv = stride() * (rows_ + 1);
    out.vertices.resize(nv);
    vertex_dirs_.resize(3 * std::size_t(nv));
    for (int k = 0; k < nv; ++k) {
        LensGridVertex& gv = out.vertices[k];
        gv.panel_px[0] = vertex_pos_[2 * k];
        gv.panel_px[1] = vertex_pos_[2 * k + 1];
        dir_of(v, &vertex_rays_[9 * k + 3], &vertex_dirs_[3 * k]);
        uv_from_dir(&vertex_dirs_[3 * k], gv.uv_g);
        if (chromatic_) {
            uv_of(v, &vertex_rays_[9 * k], gv.uv_r);
            uv_of(v, &vertex_rays_[9 * k + 6], gv.uv_b);
        } else {
            std::copy_n(gv.uv_g, 2, gv.uv_r);
            std::copy_n(gv.uv_g, 2, gv.uv_b);
        }
    }
}

void LensGrid::classify(const AtlasSize& atlas, double max_error_texels, bool interpolate, LensGridFrame& out,
                        const std::uint8_t* region) const {
    const int nv = stride() * (rows_ + 1);
    if (int(out.vertices.size()) != nv) throw Error("lens grid", "classify() needs this grid's update_vertices() first");
    const View v = make_view(view_R_, view_origin_, view_radius_);
    out.interpolated.clear();
    out.direction.clear();
    out.exact.clear();
    out.max_interpolated_error_texels = 0;
    if (!interpolate) {
        for (int j = 0; j < rows_; ++j)
            for (int i = 0; i < cols_; ++i) out.exact.push_back(std::uint32_t(j * stride() + i));
        return;
    }
    const float W = float(atlas.width), H = float(atlas.height);
    auto uvg = [&](int k) { return out.vertices[k].uv_g; };
    auto dirg = [&](int k) { return &vertex_dirs_[3 * std::size_t(k)]; };
    // Exact coordinates at every check point, then the edge midpoint errors (each edge is
    // shared by two cells).
    const int nh = cols_ * (rows_ + 1), nvm = stride() * rows_;
    centre_uv_.resize(2 * std::size_t(cell_count()));
    hmid_uv_.resize(2 * std::size_t(nh));
    vmid_uv_.resize(2 * std::size_t(nvm));
    for (int c = 0; c < cell_count(); ++c) uv_of(v, &centre_rays_[3 * c], &centre_uv_[2 * c]);
    for (int m = 0; m < nh; ++m) uv_of(v, &hmid_rays_[3 * m], &hmid_uv_[2 * m]);
    for (int m = 0; m < nvm; ++m) uv_of(v, &vmid_rays_[3 * m], &vmid_uv_[2 * m]);
    scratch_.resize(std::size_t(nh + nvm));
    for (int j = 0; j <= rows_; ++j)
        for (int i = 0; i < cols_; ++i)
            scratch_[j * cols_ + i] =
                midpoint_error(uvg(j * stride() + i), uvg(j * stride() + i + 1), &hmid_uv_[2 * (j * cols_ + i)], W, H);
    for (int j = 0; j < rows_; ++j)
        for (int i = 0; i <= cols_; ++i)
            scratch_[nh + j * stride() + i] = midpoint_error(uvg(j * stride() + i), uvg((j + 1) * stride() + i),
                                                             &vmid_uv_[2 * (j * stride() + i)], W, H);
    const float bound = float(max_error_texels);
    kind_.assign(std::size_t(cell_count()), 2);
    cell_err_.resize(std::size_t(cell_count()));
    float d[3];
    for (int j = 0; j < rows_; ++j)
        for (int i = 0; i < cols_; ++i) {
            const int k00 = j * stride() + i, k10 = k00 + 1, k01 = k00 + stride(), k11 = k01 + 1;
            const int c = j * cols_ + i;
            // The centre lies on the drawn diagonal c00-c11.
            float err = midpoint_error(uvg(k00), uvg(k11), &centre_uv_[2 * c], W, H);
            err = std::max({err, scratch_[j * cols_ + i], scratch_[(j + 1) * cols_ + i], scratch_[nh + j * stride() + i],
                            scratch_[nh + j * stride() + i + 1]});
            // A vertex pair more than half the atlas apart in u is no interpolation at all.
            const float* a = uvg(k00);
            for (int k : {k10, k01, k11})
                if (std::abs(wrap_half(uvg(k)[0] - a[0])) > 0.25f) err = INFINITY;
            if (err <= bound) {
                kind_[c] = 0;
                cell_err_[c] = err;
                continue;
            }
            // Only for the (few) cells that fail: would interpolating directions do?
            const float* centre_ray = &centre_rays_[3 * c];
            auto dir_err = [&](int ka, int kb, const float* ray) {
                dir_of(v, ray, d);
                return direction_error(dirg(ka), dirg(kb), d, W);
            };
            const float err_dir = std::max({dir_err(k00, k11, centre_ray), dir_err(k00, k10, &hmid_rays_[3 * (j * cols_ + i)]),
                                            dir_err(k01, k11, &hmid_rays_[3 * ((j + 1) * cols_ + i)]),
                                            dir_err(k00, k01, &vmid_rays_[3 * (j * stride() + i)]),
                                            dir_err(k10, k11, &vmid_rays_[3 * (j * stride() + i + 1)])});
            if (err_dir <= bound) {
                kind_[c] = 1;
                out.max_interpolated_error_texels = std::max(out.max_interpolated_error_texels, double(err_dir));
            }
        }
    // Merge interpolated cells into 2x2 and then 4x4 blocks where the larger cell still
    // meets the bound: level L heads a block of 2^L cells each way, -1 lies inside one.
    level_.assign(std::size_t(cell_count()), 0);
    bent_.assign(std::size_t(cell_count()), 0);
    for (int L = 1; L <= max_level_; ++L) {
        const int span = 1 << L, half = span / 2;
        for (int j = 0; j + span <= rows_; j += span)
            for (int i = 0; i + span <= cols_; i += span) {
                bool whole = true;  // four blocks of the level below, all interpolated
                for (int q = 0; q < 4 && whole; ++q) {
                    const int c = (j + (q / 2) * half) * cols_ + i + (q % 2) * half;
                    whole = kind_[c] == 0 && level_[c] == L - 1;
                }
                if (!whole) continue;
                if (region) {  // every vertex of the block in one region
                    const std::uint8_t r0 = region[j * stride() + i];
                    for (int b = 0; b <= span && whole; ++b)
                        for (int a = 0; a <= span && whole; ++a) whole = region[(j + b) * stride() + i + a] == r0;
                    if (!whole || r0 == kLensGridNoMerge) continue;
                }
                // Linear where that meets the bound (cheaper per pixel), else quadratic where
                // the six triangles saved cost more than bending the pixels not yet bent.
                int bent_before = 0;
                for (int q = 0; q < 4; ++q) bent_before += bent_[(j + (q / 2) * half) * cols_ + i + (q % 2) * half];
                const bool may_bend =
                    quadratic_ && 6 * kBendPixelsPerTriangle >= (4 - bent_before) * (half * cell_) * (half * cell_);
                float err = merged_error(out, i, j, span, W, H, false, bound);
                const bool bent = err > bound;
                if (bent && may_bend) err = merged_error(out, i, j, span, W, H, true, bound);
                if (err > bound) continue;
                for (int b = 0; b < span; ++b)
                    for (int a = 0; a < span; ++a) level_[(j + b) * cols_ + i + a] = -1;
                level_[j * cols_ + i] = std::int8_t(L);
                bent_[j * cols_ + i] = bent;
                cell_err_[j * cols_ + i] = err;
            }
    }
    for (int j = 0; j < rows_; ++j)
        for (int i = 0; i < cols_; ++i) {
            const int c = j * cols_ + i;
            const std::uint32_t k00 = std::uint32_t(j * stride() + i);
            if (kind_[c] == 0) {
                if (level_[c] < 0) continue;
                out.interpolated.push_back(k00 | (std::uint32_t(level_[c]) << kLensGridLevelShift) |
                                           (bent_[c] ? kLensGridQuadraticBit : 0u));
                out.max_interpolated_error_texels =
                    std::max(out.max_interpolated_error_texels, double(cell_err_[c]));
            } else {
                (kind_[c] == 1 ? out.direction : out.exact).push_back(k00);
            }
        }
}

// The interpolation error of a block of span x span cells drawn as one cell, linearly
// or quadratically, at every check point inside it (or some error past `bound`, as soon
// as one is found): green at the covered cells'
// vertices, centres and edge midpoints; for a quadratic block also red and blue at its
// vertices (their bend is green's, checked where their exact coordinates are at hand).
float LensGrid::merged_error(const LensGridFrame& f, int i, int j, int span, float W, float H, bool quadratic,
                             float bound) const {
    auto k_of = [&](int a, int b) { return (j + b) * stride() + i + a; };
    auto uv_at = [&](int a, int b, int ch) {
        const LensGridVertex& v = f.vertices[k_of(a, b)];
        return ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
    };
    const float u_ref = f.vertices[k_of(0, 0)].uv_g[0];
    // Vertices more than a quarter of the atlas apart in u: no interpolation at all.
    const BlockNodes nodes = block_nodes(span);
    for (const auto& n : nodes.corner)
        if (std::abs(wrap_half(uv_at(n[0], n[1], 1)[0] - u_ref)) > 0.25f) return INFINITY;
    if (quadratic)
        for (const auto& n : nodes.mid)
            if (std::abs(wrap_half(uv_at(n[0], n[1], 1)[0] - u_ref)) > 0.25f) return INFINITY;
    float c[4][2], dev[5][2];
    block_controls<float>(uv_at, span, quadratic, 1, u_ref, c, dev);
    const float x0 = vertex_pos_[2 * k_of(0, 0)], y0 = vertex_pos_[2 * k_of(0, 0) + 1];
    const float sx = 1.0f / (vertex_pos_[2 * k_of(span, span)] - x0), sy = 1.0f / (vertex_pos_[2 * k_of(span, span) + 1] - y0);
    float worst = 0;
    const float give_up = bound * bound;  // past the bound the rest need not be checked
    auto check = [&](const float (&cc)[4][2], float x, float y, const float* exact) {
        float m[2];
        block_value(cc, dev, (x - x0) * sx, (y - y0) * sy, m);
        const float cos_lat = grid_cos_lat((0.5f - exact[1]) * float(kPi));
        const float du = wrap_half(exact[0] - m[0]) * W * cos_lat, dv = (exact[1] - m[1]) * H;
        worst = std::max(worst, du * du + dv * dv);
    };
    for (int b = 0; b <= span; ++b)
        for (int a = 0; a <= span; ++a) {
            const int k = k_of(a, b);
            check(c, vertex_pos_[2 * k], vertex_pos_[2 * k + 1], f.vertices[k].uv_g);
            if (a < span) {  // the horizontal edge to the right of this vertex
                const int m = (j + b) * cols_ + i + a;
                check(c, 0.5f * (vertex_pos_[2 * k] + vertex_pos_[2 * k + 2]), vertex_pos_[2 * k + 1], &hmid_uv_[2 * m]);
            }
            if (b < span) {  // the vertical edge below it
                check(c, vertex_pos_[2 * k], 0.5f * (vertex_pos_[2 * k + 1] + vertex_pos_[2 * (k + stride()) + 1]),
                      &vmid_uv_[2 * k]);
            }
            if (a < span && b < span) {
                const int cc = (j + b) * cols_ + i + a;
                check(c, 0.5f * (vertex_pos_[2 * k] + vertex_pos_[2 * k + 2]),
                      0.5f * (vertex_pos_[2 * k + 1] + vertex_pos_[2 * (k + stride()) + 1]), &centre_uv_[2 * cc]);
            }
            if (worst > give_up) return std::sqrt(worst);
        }
    if (quadratic && chromatic_)
        for (int ch : {0, 2}) {
            float cc[4][2], unused[5][2];
            block_controls<float>(uv_at, span, false, ch, u_ref, cc, unused);
            for (int b = 0; b <= span; ++b)
                for (int a = 0; a <= span; ++a) {
                    const int k = k_of(a, b);
                    check(cc, vertex_pos_[2 * k], vertex_pos_[2 * k + 1], uv_at(a, b, ch));
                }
        }
    return std::sqrt(worst);
}

Vec2 LensGrid::exact_uv(const HmdProfile& hmd, Eye eye, const Vec2& panel_px, int channel,
                        const Mat3& R_world_view, const Vec3& origin, double radius_m) {
    const Vec2 t = lens_tangent(hmd, eye, panel_px, channel);
    const Vec3 ray = R_world_view * Vec3(1.0, -t.x(), t.y());
    const AtlasSize unit{1, 1};
    return atlas_pixel_from_direction(unit, sphere_direction(origin, ray, radius_m));
}

Vec2 lens_grid_interpolate(const LensGrid& grid, const LensGridFrame& frame, std::uint32_t cell, double s, double t,
                           int channel) {
    const std::uint32_t k00 = lens_grid_cell_vertex(cell);
    const int span = lens_grid_cell_span(cell), stride = grid.stride();
    if (channel < 0 || channel > 2) throw Error("lens grid", "channel must be 0, 1 or 2");
    if (std::size_t(k00) + std::size_t(span) * std::size_t(stride + 1) >= frame.vertices.size() ||
        int(k00 % std::uint32_t(stride)) + span > grid.cols())
        throw Error("lens grid", "cell entry " + std::to_string(cell) + " lies outside the grid");
    auto uv_at = [&](int a, int b, int ch) {
        const LensGridVertex& v = frame.vertices[k00 + std::uint32_t(a + b * stride)];
        return ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
    };
    double c[4][2], dev[5][2], out[2];
    block_controls<double>(uv_at, span, lens_grid_cell_quadratic(cell), channel, double(frame.vertices[k00].uv_g[0]), c,
                           dev);
    block_value(c, dev, s, t, out);
    return {out[0], out[1]};
}

LensGridBox lens_grid_cell_box(const LensGrid& grid, const LensGridFrame& frame, std::uint32_t cell) {
    const std::uint32_t k00 = lens_grid_cell_vertex(cell), n = std::uint32_t(lens_grid_cell_span(cell));
    const std::uint32_t stride = std::uint32_t(grid.stride());
    if (std::size_t(k00) + std::size_t(n) * (stride + 1) >= frame.vertices.size())
        throw Error("lens grid", "cell entry " + std::to_string(cell) + " lies outside the grid");
    const double u_ref = frame.vertices[k00].uv_g[0];
    LensGridBox b;
    auto add = [&](const Vec2& p) {
        b.u0 = std::min(b.u0, p.x()), b.u1 = std::max(b.u1, p.x()), b.v0 = std::min(b.v0, p.y()), b.v1 = std::max(b.v1, p.y());
    };
    auto channel = [&](std::uint32_t k, int ch) {
        const LensGridVertex& v = frame.vertices[k];
        const float* uv = ch == 0 ? v.uv_r : ch == 1 ? v.uv_g : v.uv_b;
        return Vec2(u_ref + wrap_half(double(uv[0]) - u_ref), uv[1]);
    };
    const BlockNodes nodes = block_nodes(int(n));
    auto vertex = [&](const int (&ab)[2]) { return k00 + std::uint32_t(ab[0]) + std::uint32_t(ab[1]) * stride; };
    for (const auto& c : nodes.corner)
        for (int ch = 0; ch < 3; ++ch) add(channel(vertex(c), ch));
    if (lens_grid_cell_quadratic(cell))
        for (int e = 0; e < 5; ++e) {
            const std::uint32_t m = vertex(nodes.mid[e]), p = vertex(nodes.corner[nodes.ends[e][0]]),
                                q = vertex(nodes.corner[nodes.ends[e][1]]);
            const Vec2 bend = channel(m, 1) - 0.5 * (channel(p, 1) + channel(q, 1));
            for (int ch = 0; ch < 3; ++ch) add(0.5 * (channel(p, ch) + channel(q, ch)) + 2.0 * bend);
        }
    return b;
}

}  // namespace panoview::renderer
