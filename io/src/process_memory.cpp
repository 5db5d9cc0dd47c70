#include "panoview/io/process_memory.hpp"

#include <fstream>
#include <sstream>
#include <string>

namespace panoview::io {

std::optional<ProcessMemory> process_memory() {
    std::ifstream in("/proc/self/status");
    if (!in) return std::nullopt;
    ProcessMemory m;
    bool rss = false;
    std::string line;
    while (std::getline(in, line)) {
        // "VmRSS:     123456 kB"
        std::istringstream ls(line);
        std::string key, unit;
        std::int64_t kb = 0;
        if (!(ls >> key >> kb >> unit) || unit != "kB") continue;
        if (key == "VmRSS:") m.resident_bytes = kb * 1024, rss = true;
        if (key == "VmHWM:") m.peak_resident_bytes = kb * 1024;
    }
    if (!rss) return std::nullopt;
    return m;
}

}  // namespace panoview::io
