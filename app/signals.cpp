#include "signals.hpp"

#include <spdlog/spdlog.h>

#include <csignal>
#include <ctime>
#include <pthread.h>
#include <unistd.h>

namespace panoview::app {

namespace {
sigset_t stop_signals() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    return s;
}
}  // namespace

SignalStop::SignalStop() {
    const sigset_t set = stop_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    waiter_ = std::thread([this, set] {
        const timespec tick{0, 100'000'000};  // wakes to see quit_
        while (!quit_) {
            const int sig = sigtimedwait(&set, nullptr, &tick);
            if (sig < 0) continue;
            if (source_.stop_requested()) {
                // The second: the run did not stop; end now, with the shell's status for it.
                _exit(128 + sig);
            }
            spdlog::info("{}: stopping (again to end at once)", sig == SIGINT ? "SIGINT" : "SIGTERM");
            source_.request_stop();
        }
    });
}

SignalStop::~SignalStop() {
    quit_ = true;
    waiter_.join();
}

}  // namespace panoview::app
