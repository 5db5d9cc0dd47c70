#pragma once
// At most one message per kind per interval, counting the ones held back: the one rate
// limit shared by every path that logs bad input and goes on (the endpoints, the YARP
// robot, the robot's loop). Pure bookkeeping; the caller prints. Thread-safe.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "panoview/core/clock.hpp"

namespace panoview {

class LogLimiter {
public:
    explicit LogLimiter(TimeNs interval_ns) : interval_ns_(interval_ns) {}
    /// Whether a message of `kind` may go out at `now_ns`. When it may, `*suppressed` is how
    /// many of that kind were held back since the last one that went.
    bool admit(const std::string& kind, TimeNs now_ns, std::uint64_t* suppressed) {
        std::lock_guard<std::mutex> lk(mu_);
        auto [it, first] = entries_.try_emplace(kind);
        Entry& e = it->second;
        if (!first && now_ns - e.last_ns < interval_ns_) {
            ++e.suppressed;
            return false;
        }
        *suppressed = e.suppressed;
        e = {now_ns, 0};
        return true;
    }

private:
    struct Entry {
        TimeNs last_ns = 0;
        std::uint64_t suppressed = 0;
    };
    TimeNs interval_ns_;
    std::mutex mu_;
    std::map<std::string, Entry> entries_;
};

}  // namespace panoview
