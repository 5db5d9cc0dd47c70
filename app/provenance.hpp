#pragma once
// What a measurement was taken with: the commit, the machine and the GL driver. Reports
// name these so a reader can tell whose numbers they are reading (docs/evaluation.md).
#include <string>

#include <nlohmann/json.hpp>

namespace panoview::app {

/// The commit this program was built from, "+changes" when tracked files differed from it
/// (cmake/build_info.cmake, refreshed on every build); "unknown" outside a git checkout.
extern const char* const kBuildCommit;

struct Provenance {
    std::string commit;      ///< kBuildCommit
    std::string cpu;         ///< /proc/cpuinfo's model name
    unsigned cores = 0;      ///< logical CPUs this process may use
    double memory_gib = 0;   ///< MemTotal
    std::string os;          ///< PRETTY_NAME of /etc/os-release, and the kernel's release
    std::string gl;          ///< the GL driver a headless context gets (ContextInfo::summary)
    std::string gl_platform; ///< the EGL platform it came through
    std::string date_utc;    ///< when it was taken, ISO 8601
};

/// Reads the machine's facts and opens one headless GL context for the driver's name.
/// Never throws: a fact it cannot read is "unknown".
Provenance read_provenance();

/// A markdown list, one fact per line.
std::string provenance_markdown(const Provenance& p);
nlohmann::json provenance_json(const Provenance& p);

}  // namespace panoview::app
