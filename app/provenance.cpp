#include "provenance.hpp"

#include <spdlog/spdlog.h>
#include <sys/utsname.h>

#include <ctime>
#include <fstream>
#include <thread>

#include <fmt/format.h>

#include "panoview/gl/gl.hpp"

namespace panoview::app {
namespace {

/// The value after "key" and its separator on the first line that starts with key.
std::string field(const char* file, const std::string& key, char sep) {
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) {
        if (line.rfind(key, 0) != 0) continue;
        const auto at = line.find(sep, key.size());
        if (at == std::string::npos) continue;
        std::string v = line.substr(at + 1);
        const auto b = v.find_first_not_of(" \t\"");
        const auto e = v.find_last_not_of(" \t\"");
        return b == std::string::npos ? std::string() : v.substr(b, e - b + 1);
    }
    return {};
}

}  // namespace

Provenance read_provenance() {
    Provenance p;
    p.commit = kBuildCommit;
    p.cpu = field("/proc/cpuinfo", "model name", ':');
    if (p.cpu.empty()) p.cpu = "unknown";
    p.cores = std::thread::hardware_concurrency();
    const std::string mem = field("/proc/meminfo", "MemTotal", ':');  // "24573488 kB"
    if (!mem.empty()) p.memory_gib = std::strtod(mem.c_str(), nullptr) / (1024.0 * 1024.0);
    std::string os = field("/etc/os-release", "PRETTY_NAME", '=');
    utsname u{};
    if (uname(&u) == 0) os += (os.empty() ? "" : ", ") + std::string("Linux ") + u.release;
    p.os = os.empty() ? "unknown" : os;
    try {
        gl::HeadlessContext ctx;
        p.gl = ctx.info().summary();
        p.gl_platform = ctx.platform();
    } catch (const std::exception& e) {
        spdlog::warn("provenance: no headless GL context to name the driver: {}", e.what());
        p.gl = "unknown";
    }
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    p.date_utc = buf;
    return p;
}

std::string provenance_markdown(const Provenance& p) {
    return fmt::format(
        "- commit: `{}`\n- machine: {}, {} logical CPUs, {:.0f} GiB; {}\n- GL: {} (EGL {})\n- taken: {}\n", p.commit,
        p.cpu, p.cores, p.memory_gib, p.os, p.gl, p.gl_platform.empty() ? "-" : p.gl_platform, p.date_utc);
}

nlohmann::json provenance_json(const Provenance& p) {
    return {{"commit", p.commit}, {"cpu", p.cpu},           {"cores", p.cores},
            {"memory_gib", p.memory_gib}, {"os", p.os}, {"gl", p.gl},
            {"gl_platform", p.gl_platform}, {"date_utc", p.date_utc}};
}

}  // namespace panoview::app
