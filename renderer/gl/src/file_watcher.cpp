#include "panoview/gl/file_watcher.hpp"

#include <sys/inotify.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "panoview/core/error.hpp"

namespace panoview::gl {

namespace fs = std::filesystem;

FileWatcher::FileWatcher(TimeNs settle_ns) : settle_ns_(settle_ns) {
    fd_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd_ < 0) throw Error("file watcher", std::string("inotify_init1 failed: ") + std::strerror(errno));
}

FileWatcher::~FileWatcher() {
    if (fd_ >= 0) ::close(fd_);
}

void FileWatcher::watch(const std::vector<fs::path>& files) {
    for (const fs::path& f : files) {
        const fs::path abs = fs::weakly_canonical(f);
        files_.insert(abs);
        const fs::path dir = abs.parent_path();
        bool have = false;
        for (const auto& d : dirs_) have |= d.second == dir;
        if (have) continue;
        const int wd = inotify_add_watch(fd_, dir.c_str(), IN_CLOSE_WRITE | IN_MOVED_TO | IN_CREATE | IN_MODIFY | IN_DELETE);
        if (wd < 0) throw Error("file watcher", "cannot watch " + dir.string() + ": " + std::strerror(errno));
        dirs_.emplace_back(wd, dir);
    }
}

std::vector<fs::path> FileWatcher::poll(TimeNs now) {
    alignas(inotify_event) std::array<char, 8192> buf;
    while (true) {
        const ssize_t n = ::read(fd_, buf.data(), buf.size());
        if (n <= 0) break;  // EAGAIN: nothing more now
        for (ssize_t off = 0; off < n;) {
            const auto* ev = reinterpret_cast<const inotify_event*>(buf.data() + off);
            off += ssize_t(sizeof(inotify_event) + ev->len);
            if (ev->len == 0) continue;
            for (const auto& d : dirs_) {
                if (d.first != ev->wd) continue;
                const fs::path p = d.second / ev->name;
                if (files_.count(p)) {
                    changed_.insert(p);
                    last_event_ns_ = now;
                }
            }
        }
    }
    if (changed_.empty() || now - last_event_ns_ < settle_ns_) return {};
    std::vector<fs::path> out(changed_.begin(), changed_.end());
    changed_.clear();
    return out;
}

}  // namespace panoview::gl
