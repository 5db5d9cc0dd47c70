#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <atomic>
#include <cstring>

#include "gl_headers.hpp"
#include "panoview/core/clock.hpp"
#include "panoview/core/error.hpp"
#include "panoview/gl/gl.hpp"

namespace panoview::gl {

namespace {

const char* gl_error_name(GLenum e) {
    switch (e) {
        case GL_INVALID_ENUM: return "GL_INVALID_ENUM";
        case GL_INVALID_VALUE: return "GL_INVALID_VALUE";
        case GL_INVALID_OPERATION: return "GL_INVALID_OPERATION";
        case GL_INVALID_FRAMEBUFFER_OPERATION: return "GL_INVALID_FRAMEBUFFER_OPERATION";
        case GL_OUT_OF_MEMORY: return "GL_OUT_OF_MEMORY";
        default: return "unknown GL error";
    }
}

std::string gl_string(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "";
}

struct FormatInfo {
    GLenum internal, format, type;
};
FormatInfo format_info(TexFormat f) {
    switch (f) {
        case TexFormat::Rgba8: return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE};
        case TexFormat::Rg32ui: return {GL_RG32UI, GL_RG_INTEGER, GL_UNSIGNED_INT};
        case TexFormat::Rgba16f: return {GL_RGBA16F, GL_RGBA, GL_HALF_FLOAT};
        case TexFormat::Rgba32f: return {GL_RGBA32F, GL_RGBA, GL_FLOAT};
        case TexFormat::Rg32f: return {GL_RG32F, GL_RG, GL_FLOAT};
        case TexFormat::Depth32f: return {GL_DEPTH_COMPONENT32F, GL_DEPTH_COMPONENT, GL_FLOAT};
        case TexFormat::R16f: return {GL_R16F, GL_RED, GL_FLOAT};
        case TexFormat::R16ui: return {GL_R16UI, GL_RED_INTEGER, GL_UNSIGNED_SHORT};
        case TexFormat::R32f: return {GL_R32F, GL_RED, GL_FLOAT};
    }
    return {GL_RGBA8, GL_RGBA, GL_UNSIGNED_BYTE};
}

GLenum client_format(PixelFormat f) {
    switch (f) {
        case PixelFormat::Bgr8: return GL_BGR;
        case PixelFormat::Bgra8: return GL_BGRA;
        case PixelFormat::Rgba8: return GL_RGBA;
    }
    return GL_RGBA;
}

void GLAPIENTRY debug_callback(GLenum, GLenum type, GLuint id, GLenum severity, GLsizei,
                               const GLchar* message, const void*) {
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) {
        spdlog::debug("gl debug [{}]: {}", id, message);
    } else if (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH) {
        spdlog::error("gl debug [{}]: {}", id, message);
    } else {
        spdlog::warn("gl debug [{}]: {}", id, message);
    }
}

}  // namespace

std::string ContextInfo::summary() const {
    return "GL vendor: " + vendor + " | renderer: " + renderer + " | version: " + version +
           " | GLSL " + glsl_version + (spirv ? " | ARB_gl_spirv" : "") + (software ? " | software rasteriser" : "");
}

namespace {
// The default framebuffer's back buffer as RGBA rows into `dst`: client memory, or an
// offset into the bound pixel-pack buffer.
void read_back_pixels(int width, int height, void* dst) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, dst);
}
}  // namespace

Image read_back_buffer(int width, int height) {
    Image img(width, height, PixelFormat::Rgba8);
    read_back_pixels(width, height, img.pixels.data());
    check("read_back_buffer");
    return img;
}

bool is_software_renderer(const std::string& gl_renderer) {
    std::string r = gl_renderer;
    std::transform(r.begin(), r.end(), r.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const char* name : {"llvmpipe", "softpipe", "swr", "software rasterizer", "swiftshader"})
        if (r.find(name) != std::string::npos) return true;
    return false;
}

ContextInfo query_context_info() {
    ContextInfo i;
    i.vendor = gl_string(GL_VENDOR);
    i.renderer = gl_string(GL_RENDERER);
    i.version = gl_string(GL_VERSION);
    i.glsl_version = gl_string(GL_SHADING_LANGUAGE_VERSION);
    i.spirv = epoxy_has_gl_extension("GL_ARB_gl_spirv");
    i.software = is_software_renderer(i.renderer);
    glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &i.max_compute_work_group_invocations);
    if (epoxy_gl_version() < 45)
        throw Error("gl", "OpenGL 4.5 is required, the context offers " + i.version);
    return i;
}

void enable_debug_output() {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(debug_callback, nullptr);
}

void check(const char* where) {
    GLenum e = glGetError();
    if (e == GL_NO_ERROR) return;
    std::string msg = gl_error_name(e);
    while ((e = glGetError()) != GL_NO_ERROR) msg += std::string(", ") + gl_error_name(e);
    throw Error(std::string("gl: ") + where, msg);
}

Handle& Handle::operator=(Handle&& o) noexcept {
    if (this != &o) {
        reset();
        id_ = o.id_;
        deleter_ = o.deleter_;
        o.id_ = 0;
    }
    return *this;
}

void Handle::reset() {
    if (id_ && deleter_) deleter_(id_);
    id_ = 0;
}

// ---- Texture2D -------------------------------------------------------------------------

int Texture2D::full_mip_levels(int w, int h) {
    int levels = 1;
    while ((std::max(w, h) >> levels) > 0) ++levels;
    return levels;
}

void Texture2D::generate_mipmaps() {
    glGenerateTextureMipmap(id());
    check("Texture2D::generate_mipmaps");
}

void Texture2D::upload_floats(const std::vector<float>& data) {
    if (format_ != TexFormat::Rg32f || data.size() != size_t(w_) * h_ * 2)
        throw Error("gl: Texture2D::upload_floats", "needs an rg32f texture and 2 floats per texel");
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(id(), 0, 0, 0, w_, h_, GL_RG, GL_FLOAT, data.data());
    check("Texture2D::upload_floats");
}

namespace {
std::atomic<std::size_t> g_allocated_bytes{0};

std::size_t bytes_per_texel(TexFormat f) {
    switch (f) {
        case TexFormat::Rgba8: return 4;
        case TexFormat::Rg32ui: return 8;
        case TexFormat::Rgba16f: return 8;
        case TexFormat::Rgba32f: return 16;
        case TexFormat::Rg32f: return 8;
        case TexFormat::Depth32f: return 4;
        case TexFormat::R16f: return 2;
        case TexFormat::R16ui: return 2;
        case TexFormat::R32f: return 4;
    }
    return 4;
}
}  // namespace

std::size_t allocated_bytes() { return g_allocated_bytes.load(); }

MemoryTicket::MemoryTicket(std::size_t bytes) : bytes_(bytes) { g_allocated_bytes += bytes; }
MemoryTicket& MemoryTicket::operator=(MemoryTicket&& o) noexcept {
    if (this != &o) {
        g_allocated_bytes -= bytes_;
        bytes_ = o.bytes_;
        o.bytes_ = 0;
    }
    return *this;
}
MemoryTicket::~MemoryTicket() { g_allocated_bytes -= bytes_; }

std::optional<GpuMemoryInfo> gpu_memory_info() {
    // Both queries are vendor extensions; neither exists on Mesa's software drivers.
    if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) {
        GLint total = -1, avail = -1;
        glGetIntegerv(0x9048 /* GPU_MEMORY_INFO_TOTAL_AVAILABLE_MEMORY_NVX */, &total);
        glGetIntegerv(0x9049 /* GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX */, &avail);
        return GpuMemoryInfo{total, avail, "GL_NVX_gpu_memory_info"};
    }
    if (epoxy_has_gl_extension("GL_ATI_meminfo")) {
        GLint v[4] = {-1, -1, -1, -1};
        glGetIntegerv(0x87FC /* TEXTURE_FREE_MEMORY_ATI */, v);
        return GpuMemoryInfo{-1, v[0], "GL_ATI_meminfo"};
    }
    return std::nullopt;
}

Texture2D::Texture2D(int width, int height, TexFormat format, int levels) : w_(width), h_(height), format_(format) {
    if (width <= 0 || height <= 0) throw Error("gl: Texture2D", "size must be positive");
    GLint max_size = 0;
    glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_size);
    if (width > max_size || height > max_size)
        throw Error("gl: Texture2D", std::to_string(width) + "x" + std::to_string(height) +
                                         " exceeds GL_MAX_TEXTURE_SIZE " + std::to_string(max_size));
    GLuint id = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &id);
    h = Handle(id, [](unsigned i) { glDeleteTextures(1, &i); });
    glTextureStorage2D(id, std::max(1, levels), format_info(format).internal, width, height);
    set_sampling(Filter::Nearest, Wrap::ClampToEdge);
    check("Texture2D storage");
    std::size_t bytes = 0;
    for (int l = 0, lw = width, lh = height; l < std::max(1, levels); ++l, lw = std::max(1, lw / 2), lh = std::max(1, lh / 2))
        bytes += std::size_t(lw) * std::size_t(lh) * bytes_per_texel(format);
    ticket_ = MemoryTicket(bytes);
}

void Texture2D::set_sampling(Filter f, Wrap w) {
    const GLint filter = f == Filter::Nearest ? GL_NEAREST : GL_LINEAR;
    glTextureParameteri(id(), GL_TEXTURE_MIN_FILTER, f == Filter::Trilinear ? GL_LINEAR_MIPMAP_LINEAR : filter);
    glTextureParameteri(id(), GL_TEXTURE_MAG_FILTER, filter);
    glTextureParameteri(id(), GL_TEXTURE_WRAP_S, w == Wrap::ClampToEdge ? GL_CLAMP_TO_EDGE : GL_REPEAT);
    glTextureParameteri(id(), GL_TEXTURE_WRAP_T, w == Wrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
}

void Texture2D::upload(const Image& img) {
    if (img.width != w_ || img.height != h_)
        throw Error("gl: Texture2D::upload", "image size does not match the texture");
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(id(), 0, 0, 0, w_, h_, client_format(img.format), GL_UNSIGNED_BYTE, img.pixels.data());
    check("Texture2D::upload");
}

void Texture2D::upload_from(const Buffer& pbo, std::size_t offset, PixelFormat fmt, int width, int height) {
    if (width != w_ || height != h_)
        throw Error("gl: Texture2D::upload_from", "image size does not match the texture");
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo.id());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(id(), 0, 0, 0, width, height, client_format(fmt), GL_UNSIGNED_BYTE,
                        reinterpret_cast<const void*>(offset));
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    check("Texture2D::upload_from");
}

void Texture2D::clear_zero() {
    const auto fi = format_info(format_);
    const std::uint32_t zero[4] = {0, 0, 0, 0};
    glClearTexImage(id(), 0, fi.format, fi.type, zero);
    check("Texture2D::clear_zero");
}

void Texture2D::clear_float(float value) {
    if (format_ != TexFormat::R16f && format_ != TexFormat::R32f)
        throw Error("gl: Texture2D::clear_float", "needs a one-channel float texture");
    glClearTexImage(id(), 0, GL_RED, GL_FLOAT, &value);
    check("Texture2D::clear_float");
}

void Texture2D::upload_u16(const std::uint16_t* data, std::size_t count) {
    if (format_ != TexFormat::R16ui || count != size_t(w_) * h_)
        throw Error("gl: Texture2D::upload_u16", "needs an r16ui texture and one value per texel");
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 2);
    glTextureSubImage2D(id(), 0, 0, 0, w_, h_, GL_RED_INTEGER, GL_UNSIGNED_SHORT, data);
    check("Texture2D::upload_u16");
}

void Texture2D::upload_r32f(const std::vector<float>& data) {
    if (format_ != TexFormat::R32f || data.size() != size_t(w_) * h_)
        throw Error("gl: Texture2D::upload_r32f", "needs an r32f texture and one float per texel");
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(id(), 0, 0, 0, w_, h_, GL_RED, GL_FLOAT, data.data());
    check("Texture2D::upload_r32f");
}

std::vector<float> Texture2D::read_floats() const {
    if (format_ != TexFormat::R16f && format_ != TexFormat::R32f)
        throw Error("gl: Texture2D::read_floats", "needs a one-channel float texture");
    std::vector<float> v(static_cast<size_t>(w_) * h_);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(id(), 0, GL_RED, GL_FLOAT, static_cast<GLsizei>(v.size() * 4), v.data());
    check("Texture2D::read_floats");
    return v;
}

Image Texture2D::read_rgba8() const {
    if (format_ != TexFormat::Rgba8) throw Error("gl: Texture2D::read_rgba8", "not an rgba8 texture");
    Image img(w_, h_, PixelFormat::Rgba8);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(img.pixels.size()),
                      img.pixels.data());
    check("Texture2D::read_rgba8");
    return img;
}

std::vector<std::uint32_t> Texture2D::read_rg32ui() const {
    if (format_ != TexFormat::Rg32ui) throw Error("gl: Texture2D::read_rg32ui", "not an rg32ui texture");
    std::vector<std::uint32_t> v(static_cast<size_t>(w_) * h_ * 2);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glGetTextureImage(id(), 0, GL_RG_INTEGER, GL_UNSIGNED_INT, static_cast<GLsizei>(v.size() * 4), v.data());
    check("Texture2D::read_rg32ui");
    return v;
}

void Texture2D::bind_sampler(int unit) const { glBindTextureUnit(unit, id()); }

void Texture2D::bind_image(int unit, Access access) const {
    const GLenum a = access == Access::Read ? GL_READ_ONLY : access == Access::Write ? GL_WRITE_ONLY : GL_READ_WRITE;
    glBindImageTexture(unit, id(), 0, GL_FALSE, 0, a, format_info(format_).internal);
}

// ---- Buffer ----------------------------------------------------------------------------

Buffer::Buffer(std::size_t bytes, Usage usage, const void* data) : size_(bytes) {
    GLuint id = 0;
    glCreateBuffers(1, &id);
    h = Handle(id, [](unsigned i) { glDeleteBuffers(1, &i); });
    GLbitfield flags = 0;
    if (usage == Usage::Dynamic) flags = GL_DYNAMIC_STORAGE_BIT;
    if (usage == Usage::PersistentWrite) flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
    if (usage == Usage::PersistentRead) flags = GL_MAP_READ_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
    glNamedBufferStorage(id, static_cast<GLsizeiptr>(bytes), data, flags);
    ticket_ = MemoryTicket(bytes);
    if (usage == Usage::PersistentWrite || usage == Usage::PersistentRead) {
        mapped_ = static_cast<std::uint8_t*>(glMapNamedBufferRange(id, 0, static_cast<GLsizeiptr>(bytes), flags));
        if (!mapped_) check("Buffer map");
    }
    check("Buffer storage");
}

void Buffer::write(std::size_t offset, const void* data, std::size_t bytes) {
    if (offset + bytes > size_) throw Error("gl: Buffer::write", "write past the end of the buffer");
    glNamedBufferSubData(id(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes), data);
}

void Buffer::copy_from(const Buffer& src, std::size_t bytes) {
    if (bytes > src.size_ || bytes > size_)
        throw Error("gl: Buffer::copy_from", "copy of " + std::to_string(bytes) + " bytes from a buffer of " +
                                                 std::to_string(src.size_) + " into one of " + std::to_string(size_));
    glCopyNamedBufferSubData(src.id(), id(), 0, 0, static_cast<GLsizeiptr>(bytes));
    check("Buffer::copy_from");
}

void Buffer::bind_uniform(int binding) const { glBindBufferBase(GL_UNIFORM_BUFFER, binding, id()); }
void Buffer::bind_uniform_range(int binding, std::size_t offset, std::size_t bytes) const {
    glBindBufferRange(GL_UNIFORM_BUFFER, binding, id(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes));
}
void Buffer::bind_storage(int binding) const { glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, id()); }

// ---- Fence -----------------------------------------------------------------------------

Fence::~Fence() {
    if (sync_) glDeleteSync(static_cast<GLsync>(sync_));
}

Fence& Fence::operator=(Fence&& o) noexcept {
    if (this != &o) {
        if (sync_) glDeleteSync(static_cast<GLsync>(sync_));
        sync_ = o.sync_;
        o.sync_ = nullptr;
    }
    return *this;
}

void Fence::insert() {
    if (sync_) glDeleteSync(static_cast<GLsync>(sync_));
    sync_ = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
}

bool Fence::signalled() const { return wait(0); }

bool Fence::wait(std::int64_t timeout_ns) const {
    if (!sync_) return true;
    const GLenum r = glClientWaitSync(static_cast<GLsync>(sync_), GL_SYNC_FLUSH_COMMANDS_BIT,
                                      static_cast<GLuint64>(std::max<std::int64_t>(timeout_ns, 0)));
    return r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED;
}

// ---- AsyncReadback -------------------------------------------------------------------

AsyncReadback::AsyncReadback(int width, int height, int slots) : w_(width), h_(height) {
    if (width <= 0 || height <= 0 || slots < 1) throw Error("gl: AsyncReadback", "needs a size and at least one slot");
    for (int i = 0; i < slots; ++i)
        slots_.push_back({Buffer(std::size_t(width) * height * 4, Buffer::Usage::PersistentRead), Fence(), 0});
}

AsyncReadback::Slot* AsyncReadback::free_slot() {
    if (used_.size() == slots_.size()) return nullptr;
    int i = 0;
    while (std::find(used_.begin(), used_.end(), i) != used_.end()) ++i;
    return &slots_[std::size_t(i)];
}

// Only once the copy is queued (a failed one throws first and leaves the slot free).
void AsyncReadback::started(Slot& s, std::uint64_t tag) {
    s.fence.insert();
    glFlush();
    s.tag = tag;
    used_.push_back(int(&s - slots_.data()));
}

bool AsyncReadback::start(const Texture2D& tex, std::uint64_t tag) {
    if (tex.format() != TexFormat::Rgba8 || tex.width() != w_ || tex.height() != h_)
        throw Error("gl: AsyncReadback", "texture is not the rgba8 size this readback was made for");
    Slot* s = free_slot();
    if (!s) return false;
    glBindBuffer(GL_PIXEL_PACK_BUFFER, s->pbo.id());
    glGetTextureImage(tex.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(s->pbo.size()), nullptr);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    check("AsyncReadback::start");
    started(*s, tag);
    return true;
}

bool AsyncReadback::start_from_back_buffer(std::uint64_t tag) {
    Slot* s = free_slot();
    if (!s) return false;
    glBindBuffer(GL_PIXEL_PACK_BUFFER, s->pbo.id());
    read_back_pixels(w_, h_, nullptr);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    check("AsyncReadback::start_from_back_buffer");
    started(*s, tag);
    return true;
}

AsyncReadback::Done AsyncReadback::take(Slot& s) {
    Done d{s.tag, Image(w_, h_, PixelFormat::Rgba8)};
    const std::size_t row = std::size_t(w_) * 4;
    for (int y = 0; y < h_; ++y)  // GL rows run bottom-up; images are top row first
        std::memcpy(d.image.pixels.data() + std::size_t(y) * row, s.pbo.mapped() + std::size_t(h_ - 1 - y) * row, row);
    return d;
}

std::optional<AsyncReadback::Done> AsyncReadback::poll() {
    if (used_.empty() || !slots_[std::size_t(used_.front())].fence.signalled()) return std::nullopt;
    Done d = take(slots_[std::size_t(used_.front())]);
    used_.erase(used_.begin());
    return d;
}

std::vector<AsyncReadback::Done> AsyncReadback::drain() {
    std::vector<Done> out;
    for (int i : used_) {
        Slot& s = slots_[std::size_t(i)];
        if (s.fence.wait(2'000'000'000)) out.push_back(take(s));
    }
    used_.clear();
    return out;
}

// ---- GpuTimeline -------------------------------------------------------------------

GpuTimeline::GpuTimeline(std::size_t capacity) : queries_(std::max<std::size_t>(capacity, 2)), resolved_(queries_.size(), -1) {
    glGenQueries(GLsizei(queries_.size()), queries_.data());
    check("GpuTimeline: glGenQueries");
    calibrate();
}

GpuTimeline::~GpuTimeline() { glDeleteQueries(GLsizei(queries_.size()), queries_.data()); }

void GpuTimeline::calibrate() {
    // The GPU clock's origin is the driver's: read it next to the CPU clock, taking the
    // CPU time half-way between two reads to cancel the call's own duration.
    const std::int64_t a = monotonic_now_ns();
    GLint64 gpu = 0;
    glGetInteger64v(GL_TIMESTAMP, &gpu);
    const std::int64_t b = monotonic_now_ns();
    gpu_to_cpu_ns_ = (a + (b - a) / 2) - std::int64_t(gpu);
    calibrated_at_ns_ = b;
}

std::uint64_t GpuTimeline::mark() {
    if (monotonic_now_ns() - calibrated_at_ns_ > 1'000'000'000) calibrate();
    const std::uint64_t id = next_++;
    const std::size_t slot = id % queries_.size();
    glQueryCounter(queries_[slot], GL_TIMESTAMP);
    resolved_[slot] = -1;
    return id;
}

bool GpuTimeline::pending(std::uint64_t id) const {
    return id > 0 && id < next_ && next_ - id <= queries_.size() && resolved_[id % queries_.size()] < 0;
}

std::optional<std::int64_t> GpuTimeline::time_ns(std::uint64_t id) {
    if (id == 0 || id >= next_ || next_ - id > queries_.size()) return std::nullopt;
    const std::size_t slot = id % queries_.size();
    if (resolved_[slot] >= 0) return resolved_[slot];
    GLint available = 0;
    glGetQueryObjectiv(queries_[slot], GL_QUERY_RESULT_AVAILABLE, &available);
    if (!available) return std::nullopt;
    GLuint64 gpu = 0;
    glGetQueryObjectui64v(queries_[slot], GL_QUERY_RESULT, &gpu);
    resolved_[slot] = std::int64_t(gpu) + gpu_to_cpu_ns_;
    return resolved_[slot];
}

// ---- Program ---------------------------------------------------------------------------

namespace {

GLenum stage_enum(ShaderStage s) {
    switch (s) {
        case ShaderStage::Vertex: return GL_VERTEX_SHADER;
        case ShaderStage::Fragment: return GL_FRAGMENT_SHADER;
        case ShaderStage::Compute: return GL_COMPUTE_SHADER;
    }
    return GL_COMPUTE_SHADER;
}

std::string shader_log(GLuint s) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::string log(std::max(len, 1), '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    return log.c_str();
}

}  // namespace

Program::Program(const std::vector<Stage>& stages) {
    const GLuint prog = glCreateProgram();
    h = Handle(prog, [](unsigned i) { glDeleteProgram(i); });
    std::vector<GLuint> shaders;
    for (const Stage& st : stages) {
        const GLuint s = glCreateShader(stage_enum(st.stage));
        shaders.push_back(s);
        if (!st.spirv.empty()) {
            glShaderBinary(1, &s, GL_SHADER_BINARY_FORMAT_SPIR_V_ARB, st.spirv.data(),
                           static_cast<GLsizei>(st.spirv.size() * 4));
            glSpecializeShaderARB(s, "main", 0, nullptr, nullptr);
        } else {
            const char* src = st.glsl.c_str();
            glShaderSource(s, 1, &src, nullptr);
            glCompileShader(s);
        }
        GLint ok = 0;
        glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
        if (!ok) {
            const std::string log = shader_log(s);
            for (GLuint x : shaders) glDeleteShader(x);
            throw Error("gl: " + st.name, "driver rejected the shader: " + log);
        }
        glAttachShader(prog, s);
    }
    glLinkProgram(prog);
    for (GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(prog, GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(prog, GL_INFO_LOG_LENGTH, &len);
        std::string log(std::max(len, 1), '\0');
        glGetProgramInfoLog(prog, len, nullptr, log.data());
        throw Error("gl: " + (stages.empty() ? std::string("program") : stages.front().name),
                    "link failed: " + std::string(log.c_str()));
    }
    for (const Stage& st : stages)
        if (st.stage == ShaderStage::Compute) glGetProgramiv(prog, GL_COMPUTE_WORK_GROUP_SIZE, local_size_.data());
    check("Program link");
}

void Program::use() const { glUseProgram(id()); }

namespace {
std::optional<Program::BlockLayout> block_layout(GLuint prog, GLenum interface, const std::string& name) {
    const GLuint index = glGetProgramResourceIndex(prog, interface, name.c_str());
    if (index == GL_INVALID_INDEX) return std::nullopt;
    const GLenum props[2] = {GL_BUFFER_BINDING, GL_BUFFER_DATA_SIZE};
    GLint values[2] = {-1, 0};
    glGetProgramResourceiv(prog, interface, index, 2, props, 2, nullptr, values);
    return Program::BlockLayout{values[0], values[1]};
}
}  // namespace

std::optional<Program::BlockLayout> Program::uniform_block(const std::string& name) const {
    return block_layout(id(), GL_UNIFORM_BLOCK, name);
}
std::optional<Program::BlockLayout> Program::storage_block(const std::string& name) const {
    return block_layout(id(), GL_SHADER_STORAGE_BLOCK, name);
}

// ---- Framebuffer, VertexArray, state ----------------------------------------------------------

Framebuffer::Framebuffer(const Texture2D& color) {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    h = Handle(id, [](unsigned i) { glDeleteFramebuffers(1, &i); });
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, color.id(), 0);
    const GLenum status = glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) throw Error("gl: Framebuffer", "incomplete framebuffer");
}

Framebuffer::Framebuffer(const Texture2D& color, const Texture2D& depth) {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    h = Handle(id, [](unsigned i) { glDeleteFramebuffers(1, &i); });
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, color.id(), 0);
    glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, depth.id(), 0);
    if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("gl: Framebuffer", "incomplete framebuffer (colour + depth)");
}

Framebuffer::Framebuffer(const Texture2D& color0, const Texture2D& color1, const Texture2D& depth) {
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    h = Handle(id, [](unsigned i) { glDeleteFramebuffers(1, &i); });
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT0, color0.id(), 0);
    glNamedFramebufferTexture(id, GL_COLOR_ATTACHMENT1, color1.id(), 0);
    glNamedFramebufferTexture(id, GL_DEPTH_ATTACHMENT, depth.id(), 0);
    const GLenum bufs[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
    glNamedFramebufferDrawBuffers(id, 2, bufs);
    if (glCheckNamedFramebufferStatus(id, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw Error("gl: Framebuffer", "incomplete framebuffer (two colours + depth)");
}

void Framebuffer::clear_attachment(int i, float value) const {
    const float v[4] = {value, value, value, value};
    glClearNamedFramebufferfv(h.id(), GL_COLOR, i, v);
    check("Framebuffer::clear_attachment");
}

void Framebuffer::bind() const { glBindFramebuffer(GL_FRAMEBUFFER, h.id()); }
void Framebuffer::bind_default() { glBindFramebuffer(GL_FRAMEBUFFER, 0); }

void copy_texture_region(const Texture2D& src, unsigned dst, int src_x, int src_y, int w, int h, int dst_x, int dst_y) {
    glCopyImageSubData(src.id(), GL_TEXTURE_2D, 0, src_x, src_y, 0, dst, GL_TEXTURE_2D, 0, dst_x, dst_y, 0, w, h, 1);
    check("copy_texture_region (glCopyImageSubData)");
}

FlippedCopier::FlippedCopier() {
    GLuint ids[2] = {0, 0};
    glCreateFramebuffers(2, ids);
    read_ = Handle(ids[0], [](unsigned i) { glDeleteFramebuffers(1, &i); });
    draw_ = Handle(ids[1], [](unsigned i) { glDeleteFramebuffers(1, &i); });
}

void FlippedCopier::copy(const Texture2D& src, unsigned dst, int dst_height, int x, int y, int w, int h) {
    glNamedFramebufferTexture(read_.id(), GL_COLOR_ATTACHMENT0, src.id(), 0);
    glNamedFramebufferTexture(draw_.id(), GL_COLOR_ATTACHMENT0, dst, 0);
    glNamedFramebufferReadBuffer(read_.id(), GL_COLOR_ATTACHMENT0);
    glNamedFramebufferDrawBuffer(draw_.id(), GL_COLOR_ATTACHMENT0);
    // sRGB destinations get the bytes as they are (no encode on the way): the atlases hold
    // encoded colour already.
    glDisable(GL_FRAMEBUFFER_SRGB);
    // A blit whose destination rows run the other way flips them: src y0..y1 -> dst y1'..y0'.
    glBlitNamedFramebuffer(read_.id(), draw_.id(), x, y, x + w, y + h, x, dst_height - y, x + w, dst_height - y - h,
                           GL_COLOR_BUFFER_BIT, GL_NEAREST);
    check("FlippedCopier::copy (glBlitNamedFramebuffer)");
}

void upload_texture_rgba8(unsigned dst, const Image& img) {
    if (img.format != PixelFormat::Rgba8) throw Error("gl: upload_texture_rgba8", "not an RGBA image");
    const std::size_t row = std::size_t(img.width) * 4;
    std::vector<std::uint8_t> flipped(img.pixels.size());
    for (int y = 0; y < img.height; ++y)
        std::memcpy(flipped.data() + std::size_t(img.height - 1 - y) * row, img.pixels.data() + std::size_t(y) * row, row);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage2D(dst, 0, 0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, flipped.data());
    check("upload_texture_rgba8");
}

Image read_texture_rgba8(unsigned texture, int width, int height) {
    Image img(width, height, PixelFormat::Rgba8);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(texture, 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(img.pixels.size()), img.pixels.data());
    check("read_texture_rgba8");
    return img;
}

Mesh::Mesh(const std::vector<float>& vertices, const std::vector<unsigned>& indices,
           const std::vector<int>& attribute_sizes)
    : vbo_(vertices.size() * sizeof(float), Buffer::Usage::Static, vertices.data()),
      ibo_(indices.size() * sizeof(unsigned), Buffer::Usage::Static, indices.data()),
      index_count_(static_cast<int>(indices.size())) {
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    vao_ = Handle(vao, [](unsigned i) { glDeleteVertexArrays(1, &i); });
    int stride = 0;
    for (int s : attribute_sizes) stride += s;
    int offset = 0;
    for (size_t a = 0; a < attribute_sizes.size(); ++a) {
        glEnableVertexArrayAttrib(vao, GLuint(a));
        glVertexArrayAttribFormat(vao, GLuint(a), attribute_sizes[a], GL_FLOAT, GL_FALSE, GLuint(offset * sizeof(float)));
        glVertexArrayAttribBinding(vao, GLuint(a), 0);
        offset += attribute_sizes[a];
    }
    glVertexArrayVertexBuffer(vao, 0, vbo_.id(), 0, GLsizei(stride * sizeof(float)));
    glVertexArrayElementBuffer(vao, ibo_.id());
    check("Mesh");
}

void Mesh::draw() const {
    glBindVertexArray(vao_.id());
    glDrawElements(GL_TRIANGLES, index_count_, GL_UNSIGNED_INT, nullptr);
}

VertexArray::VertexArray() {
    GLuint vao = 0;
    glCreateVertexArrays(1, &vao);
    vao_ = Handle(vao, [](unsigned i) { glDeleteVertexArrays(1, &i); });
}

void VertexArray::draw_triangles(int first, int vertex_count) const {
    if (vertex_count <= 0) return;
    glBindVertexArray(vao_.id());
    glDrawArrays(GL_TRIANGLES, first, vertex_count);
}

int uniform_buffer_offset_alignment() {
    GLint a = 256;
    glGetIntegerv(GL_UNIFORM_BUFFER_OFFSET_ALIGNMENT, &a);
    return std::max(a, 16);
}
void viewport(int x, int y, int w, int h) { glViewport(x, y, w, h); }
void scissor(bool on, int x, int y, int w, int h) {
    if (!on) {
        glDisable(GL_SCISSOR_TEST);
        return;
    }
    glEnable(GL_SCISSOR_TEST);
    glScissor(x, y, w, h);
}
void clear_color_depth(float r, float g, float b, float a) {
    glClearColor(r, g, b, a);
    glClearDepthf(1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}
void blend_alpha(bool on) {
    if (on) {
        glEnable(GL_BLEND);
        glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);
    } else {
        glDisable(GL_BLEND);
    }
}
void depth_test(bool on) {
    if (on) {
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
    } else {
        glDisable(GL_DEPTH_TEST);
    }
}
void clear_color(float r, float g, float b, float a) {
    glClearColor(r, g, b, a);
    glClear(GL_COLOR_BUFFER_BIT);
}
void dispatch_compute(unsigned gx, unsigned gy, unsigned gz) {
    if (gx && gy && gz) glDispatchCompute(gx, gy, gz);
}
void barrier_images_and_textures() {
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                    GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
}
void barrier_pixel_buffers() { glMemoryBarrier(GL_PIXEL_BUFFER_BARRIER_BIT); }
void flush() { glFlush(); }
void finish() { glFinish(); }

}  // namespace panoview::gl
