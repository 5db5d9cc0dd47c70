#pragma once
// This process's memory as the kernel counts it (/proc/self/status), for the memory
// report (bench/, docs/performance.md) and the operator's exit summary.
#include <cstdint>
#include <optional>

namespace panoview::io {

struct ProcessMemory {
    std::int64_t resident_bytes = 0;       ///< VmRSS
    std::int64_t peak_resident_bytes = 0;  ///< VmHWM
};

/// nullopt where /proc/self/status is missing or unreadable (not Linux).
std::optional<ProcessMemory> process_memory();

}  // namespace panoview::io
