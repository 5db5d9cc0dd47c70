#pragma once
// Watches files for changes with Linux inotify, for shader hot reload: poll() it between
// frames (it never blocks); it reports once per burst of writes (editors write, rename
// and chmod in quick succession) after the files have been quiet for `settle_ns`.
#include <filesystem>
#include <set>
#include <vector>

#include "panoview/core/clock.hpp"

namespace panoview::gl {

class FileWatcher {
public:
    explicit FileWatcher(TimeNs settle_ns = 100'000'000);
    ~FileWatcher();
    FileWatcher(const FileWatcher&) = delete;
    FileWatcher& operator=(const FileWatcher&) = delete;

    /// Watch these files (their directories, so that editors' rename-over-save is seen).
    /// Throws panoview::Error if a directory cannot be watched.
    void watch(const std::vector<std::filesystem::path>& files);
    /// The watched files changed since the last report and have settled: returns them.
    std::vector<std::filesystem::path> poll(TimeNs now_ns = monotonic_now_ns());

private:
    int fd_ = -1;
    TimeNs settle_ns_;
    std::set<std::filesystem::path> files_;
    std::vector<std::pair<int, std::filesystem::path>> dirs_;  ///< watch descriptor -> directory
    std::set<std::filesystem::path> changed_;
    TimeNs last_event_ns_ = 0;
};

}  // namespace panoview::gl
