#include "panoview/sim/scene_renderer.hpp"

#include <algorithm>
#include <cstring>

#include "panoview/core/error.hpp"
#include "panoview/core/panorama_geometry.hpp"

#include "bindings.inc.glsl"  // the binding points the shaders use

namespace panoview::sim {

namespace {

struct EyeTarget {
    CameraIntrinsics pin;  ///< the oversized pinhole render
    gl::Texture2D color, depth, out, lut;
    gl::Framebuffer fb, out_fb;
    gl::Texture2D range, range_out;  ///< with range: the pinhole's and the camera's (R32F, metres)
    gl::Framebuffer range_out_fb;
};

// Clip space straight from OpenCV camera coordinates (x right, y down, z forward) for a
// W x H render whose row 0 is the image's top row once read back (rows flipped).
Eigen::Matrix4d clip_from_cv(const CameraIntrinsics& K, double n, double f) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
    M(0, 0) = 2 * K.fx / K.width;
    M(0, 2) = (2 * K.cx + 1) / K.width - 1;
    M(1, 1) = -2 * K.fy / K.height;
    M(1, 2) = 1 - (2 * K.cy + 1) / K.height;
    M(2, 2) = (f + n) / (f - n);
    M(2, 3) = -2 * f * n / (f - n);
    M(3, 2) = 1;
    return M;
}

}  // namespace

struct SceneRenderer::Impl {
    std::array<CameraModel, 2> cams;
    bool distort, with_range;
    gl::ShaderCompiler compiler;
    gl::Program scene_prog, lens_prog, lens_range_prog;
    std::vector<gl::Mesh> meshes;
    std::vector<int> mesh_texture;
    std::vector<gl::Texture2D> textures;
    std::array<EyeTarget, 2> eyes;
    gl::Buffer view_ubo{sizeof(SceneViewBlock), gl::Buffer::Usage::Dynamic};
    gl::VertexArray no_attributes;

    Impl(const robot::Scene& scene, const std::array<CameraModel, 2>& c, const std::filesystem::path& dir, bool d, int ss,
         bool range)
        : cams(c), distort(d), with_range(range),
          compiler(dir, gl::query_context_info().spirv ? gl::ShaderBackend::Spirv : gl::ShaderBackend::Glsl) {
        if (ss < 1 || ss > 4) throw Error("scene renderer", "supersampling must be 1..4");
        const std::vector<std::pair<std::string, std::string>> range_def =
            range ? std::vector<std::pair<std::string, std::string>>{{"RANGE", "1"}} : std::vector<std::pair<std::string, std::string>>{};
        scene_prog = compiler.build({{"scene.vert.glsl", gl::ShaderStage::Vertex, range_def},
                                     {"scene.frag.glsl", gl::ShaderStage::Fragment, range_def}});
        lens_prog = compiler.build({{"fullscreen.vert.glsl", gl::ShaderStage::Vertex, {}},
                                    {"camera_lens.frag.glsl", gl::ShaderStage::Fragment, {}}});
        if (range)
            lens_range_prog = compiler.build({{"fullscreen.vert.glsl", gl::ShaderStage::Vertex, {}},
                                              {"camera_lens.frag.glsl", gl::ShaderStage::Fragment, {{"RANGE", "1"}}}});
        for (const Image& img : scene.textures) {
            gl::Texture2D t(img.width, img.height, gl::TexFormat::Rgba8, gl::Texture2D::full_mip_levels(img.width, img.height));
            t.upload(img);
            t.generate_mipmaps();
            t.set_sampling(gl::Filter::Trilinear, gl::Wrap::Repeat);
            textures.push_back(std::move(t));
        }
        for (const auto& m : scene.meshes) {
            if (m.texture < 0 || m.texture >= int(textures.size())) throw Error("scene renderer", "mesh refers to a missing texture");
            meshes.emplace_back(m.vertices, m.indices, std::vector<int>{3, 2});
            mesh_texture.push_back(m.texture);
        }
        for (int e = 0; e < 2; ++e) {
            const CameraIntrinsics& K = cams[e].intrinsics;
            K.validate("scene renderer camera");
            EyeTarget& eye = eyes[e];
            // The pinhole render must cover every ray the (distorted) camera sees.
            double mx = std::max(K.cx + 0.5, K.width - 0.5 - K.cx) / K.fx, my = std::max(K.cy + 0.5, K.height - 0.5 - K.cy) / K.fy;
            if (distort && K.has_distortion()) {
                for (int i = 0; i <= 64; ++i) {
                    const double t = i / 64.0;
                    for (const Vec2& px : {Vec2(t * K.width - 0.5, -0.5), Vec2(t * K.width - 0.5, K.height - 0.5),
                                           Vec2(-0.5, t * K.height - 0.5), Vec2(K.width - 0.5, t * K.height - 0.5)}) {
                        const Vec3 r = unproject_pixel(K, px);
                        mx = std::max(mx, std::abs(r.x() / r.z()));
                        my = std::max(my, std::abs(r.y() / r.z()));
                    }
                }
                mx *= 1.02;
                my *= 1.02;
            }
            CameraIntrinsics& P = eye.pin;
            P.fx = K.fx * ss;
            P.fy = K.fy * ss;
            P.width = int(std::ceil(2 * mx * P.fx)) + 2;
            P.height = int(std::ceil(2 * my * P.fy)) + 2;
            P.cx = (P.width - 1) / 2.0;
            P.cy = (P.height - 1) / 2.0;
            if (!distort || !K.has_distortion()) {
                // No lens pass needed: render the camera itself (supersampled around its own centre).
                P.width = K.width * ss;
                P.height = K.height * ss;
                P.cx = (K.cx + 0.5) * ss - 0.5;
                P.cy = (K.cy + 0.5) * ss - 0.5;
            }
            eye.color = gl::Texture2D(P.width, P.height, gl::TexFormat::Rgba8);
            eye.color.set_sampling(gl::Filter::Linear, gl::Wrap::ClampToEdge);
            eye.depth = gl::Texture2D(P.width, P.height, gl::TexFormat::Depth32f);
            if (range) {
                eye.range = gl::Texture2D(P.width, P.height, gl::TexFormat::R32f);
                eye.range.set_sampling(gl::Filter::Nearest, gl::Wrap::ClampToEdge);
                eye.fb = gl::Framebuffer(eye.color, eye.range, eye.depth);
                eye.range_out = gl::Texture2D(K.width, K.height, gl::TexFormat::R32f);
                eye.range_out_fb = gl::Framebuffer(eye.range_out);
            } else {
                eye.fb = gl::Framebuffer(eye.color, eye.depth);
            }
            eye.out = gl::Texture2D(K.width, K.height, gl::TexFormat::Rgba8);
            eye.out_fb = gl::Framebuffer(eye.out);
            // The lens table, in GL row order (row 0 = the image's bottom row): for each
            // output pixel, the pinhole texture coordinate its ray lands on.
            std::vector<float> lut(size_t(K.width) * K.height * 2);
            for (int y = 0; y < K.height; ++y) {
                const int v = K.height - 1 - y;
                for (int x = 0; x < K.width; ++x) {
                    const Vec3 r = (distort && K.has_distortion()) ? unproject_pixel(K, {double(x), double(v)})
                                                                  : Vec3((x - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
                    const double u = P.fx * r.x() / r.z() + P.cx, w = P.fy * r.y() / r.z() + P.cy;
                    lut[2 * (size_t(y) * K.width + x)] = float((u + 0.5) / P.width);
                    lut[2 * (size_t(y) * K.width + x) + 1] = float(1.0 - (w + 0.5) / P.height);
                }
            }
            eye.lut = gl::Texture2D(K.width, K.height, gl::TexFormat::Rg32f);
            eye.lut.upload_floats(lut);
        }
    }
};

SceneRenderer::SceneRenderer(const robot::Scene& scene, const std::array<CameraModel, 2>& cameras,
                             const std::filesystem::path& shader_dir, bool distort, int supersample, bool range)
    : impl_(std::make_unique<Impl>(scene, cameras, shader_dir, distort, supersample, range)) {}
SceneRenderer::~SceneRenderer() = default;
bool SceneRenderer::renders_range() const { return impl_->with_range; }

Image SceneRenderer::render(int e, const YprDeg& head, DepthImage* range_out, int range_downscale) {
    if (range_out && !impl_->with_range) throw Error("scene renderer", "built without range rendering");
    if (range_out && range_downscale != 1 && range_downscale != 2 && range_downscale != 4)
        throw Error("scene renderer", "range downscale must be 1, 2 or 4");
    if (e != 0 && e != 1) throw Error("scene renderer", "eye must be 0 or 1");
    if (!head.is_finite()) throw Error("scene renderer", "head orientation is not finite");
    Impl& I = *impl_;
    EyeTarget& eye = I.eyes[e];
    const CameraModel& cam = I.cams[e];
    // World frame: the neck's rotation centre at the origin. Camera centre R * t_head_eye.
    const PlacedCamera pc = place_camera(cam, head);
    const Vec3 centre = rotation_from_ypr(head) * cam.extrinsics.t_head_eye_m;
    Eigen::Matrix4d cv_from_world = Eigen::Matrix4d::Identity();
    cv_from_world.topLeftCorner<3, 3>() = pc.R_world_cam.transpose();
    cv_from_world.topRightCorner<3, 1>() = -(pc.R_world_cam.transpose() * centre);
    const Eigen::Matrix4f M = (clip_from_cv(eye.pin, 0.05, 50.0) * cv_from_world).cast<float>();
    SceneViewBlock block;
    std::copy_n(M.data(), 16, block.clip_from_world);  // Eigen is column-major, as std140 mat4
    for (int i = 0; i < 3; ++i) block.camera_centre[i] = float(centre[i]);
    block.camera_centre[3] = 1.0f;
    I.view_ubo.write(0, &block, sizeof block);

    eye.fb.bind();
    gl::viewport(0, 0, eye.pin.width, eye.pin.height);
    gl::depth_test(true);
    gl::clear_color_depth(0.02f, 0.02f, 0.02f, 1.0f);
    if (I.with_range) eye.fb.clear_attachment(1, 0.0f);  // nothing seen: unknown
    I.scene_prog.use();
    I.view_ubo.bind_uniform(BINDING_SCENE_VIEW_BLOCK);
    for (size_t i = 0; i < I.meshes.size(); ++i) {
        I.textures[I.mesh_texture[i]].bind_sampler(BINDING_SCENE_SURFACE);
        I.meshes[i].draw();
    }
    gl::depth_test(false);
    eye.out_fb.bind();
    gl::viewport(0, 0, cam.intrinsics.width, cam.intrinsics.height);
    I.lens_prog.use();
    eye.color.bind_sampler(BINDING_CAMERA_LENS_PINHOLE);
    eye.lut.bind_sampler(BINDING_CAMERA_LENS_LUT);
    I.no_attributes.draw_triangles(3);
    if (I.with_range) {
        eye.range_out_fb.bind();
        I.lens_range_prog.use();
        eye.range.bind_sampler(BINDING_CAMERA_LENS_PINHOLE);
        eye.lut.bind_sampler(BINDING_CAMERA_LENS_LUT);
        I.no_attributes.draw_triangles(3);
    }
    gl::Framebuffer::bind_default();
    gl::check("scene render");
    if (range_out) {
        const std::vector<float> r = eye.range_out.read_floats();  // GL rows bottom-up
        const int W = cam.intrinsics.width, H = cam.intrinsics.height, f = range_downscale;
        *range_out = DepthImage(W / f, H / f);
        for (int y = 0; y < range_out->height; ++y)
            for (int x = 0; x < range_out->width; ++x) {
                double nearest = 0;
                for (int dy = 0; dy < f; ++dy)
                    for (int dx = 0; dx < f; ++dx) {
                        const double v = r[std::size_t(H - 1 - (y * f + dy)) * W + std::size_t(x * f + dx)];
                        if (v > 0 && (nearest == 0 || v < nearest)) nearest = v;
                    }
                range_out->range_mm[std::size_t(y) * range_out->width + x] = range_to_mm(nearest, 0.01);
            }
    }

    const Image rgba = eye.out.read_rgba8();  // GL rows bottom-up
    Image out(rgba.width, rgba.height, PixelFormat::Bgr8);
    for (int y = 0; y < out.height; ++y) {
        const std::uint8_t* s = rgba.row(rgba.height - 1 - y);
        std::uint8_t* d = out.row(y);
        for (int x = 0; x < out.width; ++x) {
            d[3 * x] = s[4 * x + 2];
            d[3 * x + 1] = s[4 * x + 1];
            d[3 * x + 2] = s[4 * x];
        }
    }
    return out;
}

}  // namespace panoview::sim
