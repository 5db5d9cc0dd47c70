#include "panoview/operator/view_recorder.hpp"

#include <spdlog/spdlog.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "panoview/core/error.hpp"

namespace panoview::op {

struct ViewRecorder::Impl {
    mutable std::mutex mu;
    std::condition_variable cv, space;
    std::deque<std::pair<std::uint64_t, Image>> queue;
    bool stopping = false;
    std::uint64_t written = 0, dropped = 0;
    std::string error;
    cv::VideoWriter video;
    std::thread thread;
};

ViewRecorder::ViewRecorder(const Options& o) : o_(o), impl_(std::make_unique<Impl>()) {
    if (o.width <= 0 || o.height <= 0) throw Error("recorder", "picture size must be positive");
    if (!o.video.empty()) {
        if (!impl_->video.open(o.video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), o.fps,
                               cv::Size(o.width, o.height)))
            throw Error("recorder", "cannot write " + o.video.string() + " (MJPG in AVI)");
    } else {
        std::error_code ec;
        std::filesystem::create_directories(o.png_dir, ec);
        if (ec) throw Error("recorder", "cannot create " + o.png_dir.string() + ": " + ec.message());
    }
    impl_->thread = std::thread([this] { run(); });
}

ViewRecorder::~ViewRecorder() {
    {
        std::lock_guard<std::mutex> lk(impl_->mu);
        impl_->stopping = true;
    }
    impl_->cv.notify_all();
    impl_->thread.join();
    impl_->video.release();
}

void ViewRecorder::add(std::uint64_t index, Image rgba) {
    std::unique_lock<std::mutex> lk(impl_->mu);
    if (o_.wait_when_full)
        impl_->space.wait(lk, [&] { return impl_->queue.size() < o_.queue || !impl_->error.empty(); });
    if (!impl_->error.empty()) return;
    if (rgba.width != o_.width || rgba.height != o_.height || rgba.format != PixelFormat::Rgba8) {
        ++impl_->dropped;
        return;
    }
    if (impl_->queue.size() >= o_.queue) {
        ++impl_->dropped;  // the writer is behind: the display loop must not wait for it
        return;
    }
    impl_->queue.emplace_back(index, std::move(rgba));
    impl_->cv.notify_all();
}

void ViewRecorder::run() {
    Impl& I = *impl_;
    std::unique_lock<std::mutex> lk(I.mu);
    while (true) {
        I.cv.wait(lk, [&] { return I.stopping || !I.queue.empty(); });
        if (I.queue.empty()) return;  // stopping, and everything is written
        auto [index, img] = std::move(I.queue.front());
        I.queue.pop_front();
        I.space.notify_all();
        lk.unlock();
        std::string failure;
        try {
            cv::Mat rgba(img.height, img.width, CV_8UC4, img.pixels.data()), bgr;
            cv::cvtColor(rgba, bgr, cv::COLOR_RGBA2BGR);
            if (!o_.video.empty()) {
                I.video.write(bgr);
            } else {
                char name[64];
                std::snprintf(name, sizeof name, "view_%06llu.png", static_cast<unsigned long long>(index));
                const auto p = o_.png_dir / name;
                if (!cv::imwrite(p.string(), bgr)) failure = "cannot write " + p.string();
            }
        } catch (const std::exception& e) {
            failure = e.what();
        }
        lk.lock();
        if (!failure.empty()) {
            I.error = failure;
            I.dropped += I.queue.size();
            I.queue.clear();
            I.space.notify_all();
            spdlog::error("recorder: {}; recording stopped, the run goes on", failure);
        } else {
            ++I.written;
        }
    }
}

std::uint64_t ViewRecorder::written() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->written;
}
std::uint64_t ViewRecorder::dropped() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->dropped;
}
std::string ViewRecorder::error() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->error;
}

}  // namespace panoview::op
