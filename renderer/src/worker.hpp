#pragma once
// One persistent helper thread for the display loop's CPU work that splits in two (the
// two eyes' lens grids): run() hands it a job, wait() blocks until the job is done and
// rethrows what it threw. A thread made per frame would cost more than the job saves.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace panoview::renderer {

class Worker {
public:
    Worker() : thread_([this] { loop(); }) {}
    ~Worker() {
        {
            std::lock_guard<std::mutex> lk(mu_);
            quit_ = true;
        }
        cv_.notify_all();
        thread_.join();
    }
    Worker(const Worker&) = delete;
    Worker& operator=(const Worker&) = delete;

    /// Starts `job` on the helper thread; one job at a time (wait() before the next).
    void run(std::function<void()> job) {
        {
            std::lock_guard<std::mutex> lk(mu_);
            job_ = std::move(job);
            done_ = false;
            error_ = nullptr;
        }
        cv_.notify_all();
    }
    /// Blocks until the job has finished; rethrows its exception, if any.
    void wait() {
        std::unique_lock<std::mutex> lk(mu_);
        cv_.wait(lk, [this] { return done_; });
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    }

private:
    void loop() {
        std::unique_lock<std::mutex> lk(mu_);
        for (;;) {
            cv_.wait(lk, [this] { return quit_ || job_; });
            if (quit_) return;
            std::function<void()> job = std::move(job_);
            job_ = nullptr;
            lk.unlock();
            std::exception_ptr err;
            try {
                job();
            } catch (...) {
                err = std::current_exception();
            }
            lk.lock();
            error_ = err;
            done_ = true;
            cv_.notify_all();
        }
    }

    std::mutex mu_;
    std::condition_variable cv_;
    std::function<void()> job_;
    bool done_ = true, quit_ = false;
    std::exception_ptr error_;
    std::thread thread_;  // last: starts once the state above exists
};

}  // namespace panoview::renderer
