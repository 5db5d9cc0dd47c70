#pragma once
// The thin GL layer: typed RAII objects over OpenGL 4.5 core. This folder is the only
// place in panoview that includes EGL or GL headers; everything else uses these types.
// Every call that can fail checks glGetError and throws panoview::Error naming the call.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/image.hpp"

namespace panoview::gl {

struct ContextInfo {
    std::string vendor, renderer, version, glsl_version;
    bool spirv = false;  ///< GL_ARB_gl_spirv available
    /// A CPU rasteriser (is_software_renderer): passes that trade CPU work for GPU work
    /// choose differently there (renderer's StereoPath::Auto).
    bool software = false;
    int max_compute_work_group_invocations = 0;
    std::string summary() const;
};

/// A GL 4.5 core context with no window: Mesa's surfaceless EGL platform, or EGL's
/// device platform (NVIDIA) when surfaceless is absent. Current on the creating thread.
class HeadlessContext {
public:
    struct Options {
        /// Debug context with GL debug messages routed to the log. Unset: on in debug
        /// builds of the GL layer, or when PANOVIEW_GL_DEBUG=1.
        std::optional<bool> debug;
        /// Which EGL platform: "device" (a hardware EGL device: NVIDIA, or a DRM GPU),
        /// "surfaceless" (Mesa: llvmpipe, or a Mesa GPU driver), or unset: a hardware
        /// device if there is one, else surfaceless; PANOVIEW_EGL_PLATFORM sets it too.
        std::optional<std::string> platform;
    };
    explicit HeadlessContext(const Options& opts);
    HeadlessContext() : HeadlessContext(Options{}) {}
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;
    const ContextInfo& info() const { return info_; }
    /// The EGL platform in use: "surfaceless", or "device <i> (<its extensions' vendor hint>)".
    const std::string& platform() const { return platform_; }
    /// The EGL objects behind the context, for an OpenXR runtime's EGL binding
    /// (XR_MNDX_egl_enable): EGLDisplay, EGLConfig (null: EGL_NO_CONFIG_KHR), EGLContext,
    /// and eglGetProcAddress, untyped so that no EGL header leaves this layer.
    struct NativeEgl {
        void* display = nullptr;
        void* config = nullptr;
        void* context = nullptr;
        void* (*get_proc_address)(const char*) = nullptr;
    };
    NativeEgl native() const;

private:
    void* display_ = nullptr;
    void* config_ = nullptr;
    void* context_ = nullptr;
    std::string platform_;
    ContextInfo info_;
};

/// Reads vendor/renderer/version of the current context.
ContextInfo query_context_info();
/// The current context's default framebuffer, its back buffer's lower-left w x h pixels
/// as RGBA, rows bottom-up as GL holds them (stalls: tests and tools, not a display loop).
Image read_back_buffer(int width, int height);
/// Whether a GL_RENDERER string names a rasteriser that runs on the CPU: Mesa's llvmpipe,
/// softpipe and swr, "Software Rasterizer" (Mesa's classic swrast), SwiftShader.
bool is_software_renderer(const std::string& gl_renderer);
/// Routes GL debug output of the current context to the log (needs a debug context).
void enable_debug_output();
/// Throws panoview::Error("gl: <where>", ...) if the GL error flag is set.
void check(const char* where);

/// Move-only owner of one GL object name.
class Handle {
public:
    Handle() = default;
    Handle(unsigned id, void (*deleter)(unsigned)) : id_(id), deleter_(deleter) {}
    Handle(Handle&& o) noexcept : id_(o.id_), deleter_(o.deleter_) { o.id_ = 0; }
    Handle& operator=(Handle&& o) noexcept;
    ~Handle() { reset(); }
    void reset();
    unsigned id() const { return id_; }
    explicit operator bool() const { return id_ != 0; }

private:
    unsigned id_ = 0;
    void (*deleter_)(unsigned) = nullptr;
};

enum class TexFormat { Rgba8, Rg32ui, Rgba16f, Rgba32f, Rg32f, Depth32f, R16f, R16ui, R32f };
enum class Filter { Nearest, Linear, Trilinear };
enum class Wrap { ClampToEdge, RepeatXClampY, Repeat };
enum class Access { Read, Write, ReadWrite };

class Buffer;

/// Bytes of GL storage held by this process's Texture2D and Buffer objects (what
/// panoview asked for; drivers may round up), counted at creation and release: the
/// memory report's GPU figure, and a leak check that does not depend on the driver.
std::size_t allocated_bytes();

/// Dedicated GPU memory as the driver reports it (GL_NVX_gpu_memory_info or
/// GL_ATI_meminfo). nullopt where there is no such query, as on llvmpipe, whose
/// textures live in system memory and so count in the resident set.
struct GpuMemoryInfo {
    std::int64_t total_kb = -1;      ///< -1: not reported
    std::int64_t available_kb = -1;
    std::string source;              ///< the extension it came from
};
std::optional<GpuMemoryInfo> gpu_memory_info();

/// One object's share of allocated_bytes(); moves with the object.
class MemoryTicket {
public:
    MemoryTicket() = default;
    explicit MemoryTicket(std::size_t bytes);
    MemoryTicket(MemoryTicket&& o) noexcept : bytes_(o.bytes_) { o.bytes_ = 0; }
    MemoryTicket& operator=(MemoryTicket&& o) noexcept;
    ~MemoryTicket();

private:
    std::size_t bytes_ = 0;
};

class Texture2D {
public:
    Texture2D() = default;
    Texture2D(int width, int height, TexFormat format, int levels = 1);
    /// Storage for a full mip chain (levels = 1 + floor(log2(max side))).
    static int full_mip_levels(int width, int height);
    void generate_mipmaps();
    /// Upload raw floats (Rg32f: 2 per texel), top row first as given.
    void upload_floats(const std::vector<float>& data);
    int width() const { return w_; }
    int height() const { return h_; }
    TexFormat format() const { return format_; }
    unsigned id() const { return h.id(); }
    void set_sampling(Filter f, Wrap w);
    /// Upload a whole image (its pixel format must match the texture's channel count).
    void upload(const Image& img);
    /// Upload from a pixel buffer object at a byte offset (no client-memory stall).
    void upload_from(const Buffer& pbo, std::size_t offset, PixelFormat fmt, int width, int height);
    void clear_zero();
    /// Every texel (of a one-channel float texture: R16f, R32f) to `value`.
    void clear_float(float value);
    /// Upload 16-bit unsigned values, one per texel, top row first as given (R16ui only).
    void upload_u16(const std::uint16_t* data, std::size_t count);
    /// Upload one float per texel, top row first as given (R32f only).
    void upload_r32f(const std::vector<float>& data);
    /// Read back one float per texel (R16f, R32f). Tests only: it stalls.
    std::vector<float> read_floats() const;
    /// Read back as RGBA8 (Rgba8 textures only). Tests and export only: it stalls.
    Image read_rgba8() const;
    /// Read back raw 32-bit pairs (Rg32ui textures only).
    std::vector<std::uint32_t> read_rg32ui() const;
    void bind_sampler(int unit) const;
    void bind_image(int unit, Access access) const;

private:
    Handle h;
    int w_ = 0, h_ = 0;
    TexFormat format_ = TexFormat::Rgba8;
    MemoryTicket ticket_;
};

class Buffer {
public:
    enum class Usage { Static, Dynamic, PersistentWrite, PersistentRead };
    Buffer() = default;
    Buffer(std::size_t bytes, Usage usage, const void* data = nullptr);
    unsigned id() const { return h.id(); }
    std::size_t size() const { return size_; }
    void write(std::size_t offset, const void* data, std::size_t bytes);
    /// The first `bytes` of `src` into this buffer, on the GL's side (no CPU copy): the
    /// benchmarks' measure of the GL's own copy bandwidth.
    void copy_from(const Buffer& src, std::size_t bytes);
    /// Persistent, coherent mapping (Usage::PersistentWrite and PersistentRead only).
    std::uint8_t* mapped() const { return mapped_; }
    void bind_uniform(int binding) const;
    void bind_uniform_range(int binding, std::size_t offset, std::size_t bytes) const;
    void bind_storage(int binding) const;

private:
    Handle h;
    std::size_t size_ = 0;
    std::uint8_t* mapped_ = nullptr;
    MemoryTicket ticket_;
};

/// A GPU fence; waits are bounded so a lost GPU never hangs the caller forever.
class Fence {
public:
    Fence() = default;
    ~Fence();
    Fence(Fence&& o) noexcept : sync_(o.sync_) { o.sync_ = nullptr; }
    Fence& operator=(Fence&& o) noexcept;
    void insert();
    bool signalled() const;
    /// Returns false if not signalled within timeout_ns.
    bool wait(std::int64_t timeout_ns) const;

private:
    void* sync_ = nullptr;
};

enum class ShaderStage { Vertex, Fragment, Compute };

/// A linked program. Built from SPIR-V or GLSL source by renderer's ShaderCompiler.
class Program {
public:
    struct Stage {
        ShaderStage stage;
        std::string name;                 ///< for messages: the file it came from
        std::vector<std::uint32_t> spirv; ///< used when non-empty
        std::string glsl;                 ///< used otherwise
    };
    Program() = default;
    explicit Program(const std::vector<Stage>& stages);
    unsigned id() const { return h.id(); }
    void use() const;
    /// A compute program's local size (x, y, z), from the shader's layout; {0, 0, 0} otherwise.
    std::array<int, 3> work_group_size() const { return local_size_; }
    /// An active uniform or storage block's binding and size in bytes, by block name, as
    /// the driver laid it out; nullopt when there is no such active block. Names survive
    /// only the GLSL backend (SPIR-V programs carry none): tests check the C++ mirrors.
    struct BlockLayout {
        int binding = -1;
        int size_bytes = 0;
    };
    std::optional<BlockLayout> uniform_block(const std::string& name) const;
    std::optional<BlockLayout> storage_block(const std::string& name) const;
    explicit operator bool() const { return bool(h); }

private:
    Handle h;
    std::array<int, 3> local_size_{0, 0, 0};
};

/// A colour-only framebuffer over one texture.
class Framebuffer {
public:
    Framebuffer() = default;
    explicit Framebuffer(const Texture2D& color);
    Framebuffer(const Texture2D& color, const Texture2D& depth);
    /// Two colour attachments (fragment outputs 0 and 1) and a depth buffer.
    Framebuffer(const Texture2D& color0, const Texture2D& color1, const Texture2D& depth);
    /// Clears colour attachment `i` of this framebuffer (bound or not) to `value` in every channel.
    void clear_attachment(int i, float value) const;
    void bind() const;
    static void bind_default();

private:
    Handle h;
};

/// Textures owned by someone else (an OpenXR runtime's swapchain images) are GL names;
/// these copy into and read them without taking ownership. Formats must be copy-compatible
/// (RGBA8 into RGBA8 or SRGB8_ALPHA8: the bytes are copied as they are).
/// A region of `src` into texture `dst` at (dst_x, dst_y), rows as GL holds them.
void copy_texture_region(const Texture2D& src, unsigned dst, int src_x, int src_y, int w, int h, int dst_x, int dst_y);
/// A region of `src` into `dst` (whose height is dst_height) upside down: src row y lands
/// on dst row dst_height - 1 - y. For images whose row 0 is their top (the atlases) going
/// where row 0 is the bottom (OpenGL's convention for swapchain images).
class FlippedCopier {
public:
    FlippedCopier();
    void copy(const Texture2D& src, unsigned dst, int dst_height, int x, int y, int w, int h);

private:
    Handle read_, draw_;
};
/// Writes an RGBA image (top row first) into texture `dst` of the same size, rows turned
/// to GL's bottom-up order.
void upload_texture_rgba8(unsigned dst, const Image& top_row_first);
/// Reads a 2D texture's level 0 as RGBA8, rows bottom-up as GL holds them (tests: stalls).
Image read_texture_rgba8(unsigned texture, int width, int height);

/// Interleaved float vertices + 32-bit indices; attributes given as component counts.
class Mesh {
public:
    Mesh() = default;
    Mesh(const std::vector<float>& vertices, const std::vector<unsigned>& indices,
         const std::vector<int>& attribute_sizes);
    void draw() const;

private:
    Handle vao_;
    Buffer vbo_, ibo_;
    int index_count_ = 0;
};

/// A vertex array with no attributes, for passes whose vertex shader makes its own
/// positions from gl_VertexID (core profile still requires a bound VAO).
/// Reads RGBA8 textures back without stalling the caller on the GPU: start() has the GPU
/// copy the texture into a persistently mapped pixel buffer, poll() hands out finished
/// copies oldest first (top row first). With every slot busy, start() declines and the
/// caller skips that picture: recording never holds up the display loop.
class AsyncReadback {
public:
    AsyncReadback(int width, int height, int slots = 3);
    bool start(const Texture2D& rgba8, std::uint64_t tag);
    /// The same from the default framebuffer's back buffer (a window's, before its swap;
    /// its lower-left width x height pixels).
    bool start_from_back_buffer(std::uint64_t tag);
    struct Done {
        std::uint64_t tag;
        Image image;
    };
    std::optional<Done> poll();
    /// Waits (bounded) for every copy in flight and returns them (end of a run).
    std::vector<Done> drain();
    int in_flight() const { return int(used_.size()); }
    int width() const { return w_; }
    int height() const { return h_; }

private:
    struct Slot {
        Buffer pbo;
        Fence fence;
        std::uint64_t tag = 0;
    };
    Slot* free_slot();
    void started(Slot& s, std::uint64_t tag);
    Done take(Slot& s);
    int w_, h_;
    std::vector<Slot> slots_;
    std::vector<int> used_;  ///< slot indices in flight, oldest first
};

/// When the GPU got to points in its command stream, on the CPU's monotonic clock
/// (GL_TIMESTAMP queries; the GPU clock is mapped by a calibration refreshed every second).
/// Marks never wait: a mark's time is known once the GPU passed it, a few frames later.
/// The ring holds `capacity` marks; a mark older than that is forgotten (nullopt).
class GpuTimeline {
public:
    explicit GpuTimeline(std::size_t capacity = 256);
    ~GpuTimeline();
    GpuTimeline(const GpuTimeline&) = delete;
    GpuTimeline& operator=(const GpuTimeline&) = delete;
    /// A mark after everything submitted so far. Ids count up from 1.
    std::uint64_t mark();
    /// The mark's time, once the GPU passed it; nullopt while pending or when forgotten.
    std::optional<std::int64_t> time_ns(std::uint64_t id);
    /// Whether the mark may still resolve (not forgotten, not yet read).
    bool pending(std::uint64_t id) const;

private:
    void calibrate();
    std::vector<unsigned> queries_;
    std::vector<std::int64_t> resolved_;  ///< per slot, -1 until read
    std::uint64_t next_ = 1;
    std::int64_t gpu_to_cpu_ns_ = 0;
    std::int64_t calibrated_at_ns_ = -1;
};

class VertexArray {
public:
    VertexArray();
    void draw_triangles(int vertex_count) const { draw_triangles(0, vertex_count); }
    /// Vertices [first, first + count): gl_VertexID starts at `first`.
    void draw_triangles(int first, int vertex_count) const;

private:
    Handle vao_;
};

/// GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT of the current context.
int uniform_buffer_offset_alignment();
void viewport(int x, int y, int w, int h);
/// Scissor test to the rectangle (GL window coordinates), or off.
void scissor(bool on, int x = 0, int y = 0, int w = 0, int h = 0);
void clear_color(float r, float g, float b, float a);
void clear_color_depth(float r, float g, float b, float a);
void depth_test(bool on);
/// Straight-alpha "over" blending for overlays.
void blend_alpha(bool on);
void dispatch_compute(unsigned gx, unsigned gy, unsigned gz);
/// Makes image writes visible to later image loads, texture fetches and framebuffer reads.
void barrier_images_and_textures();
void barrier_pixel_buffers();
void flush();
void finish();

}  // namespace panoview::gl
