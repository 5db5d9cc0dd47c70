#pragma once
// SIGINT and SIGTERM as a stop request, handed to the loops as a std::stop_token. A thread
// waits for the signals (sigtimedwait), so no code runs inside a signal handler; a second
// signal ends the process at once, for a run that does not stop.
#include <atomic>
#include <stop_token>
#include <thread>

namespace panoview::app {

class SignalStop {
public:
    /// Blocks SIGINT and SIGTERM in the calling thread and every thread it starts later:
    /// construct it in main() before any other thread.
    SignalStop();
    ~SignalStop();
    SignalStop(const SignalStop&) = delete;
    SignalStop& operator=(const SignalStop&) = delete;
    std::stop_token token() const { return source_.get_token(); }

private:
    std::stop_source source_;
    std::atomic<bool> quit_{false};
    std::thread waiter_;
};

}  // namespace panoview::app
