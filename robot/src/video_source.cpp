#include "panoview/robot/video_source.hpp"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <opencv2/videoio.hpp>

#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>

#include "panoview/core/error.hpp"
#include "panoview/io/orientation_track.hpp"

namespace panoview::robot {

struct VideoSource::Impl {
    cv::VideoCapture left, right;
    // The live orientation stream, read on its own thread with poll() so a silent FIFO
    // never blocks the frame loop or shutdown; the newest valid line wins.
    std::thread reader;
    std::atomic<bool> stop{false};
    std::mutex mu;
    std::optional<YprDeg> live;
    std::atomic<std::uint64_t> rejected{0};
    int fd = -1;
    bool own_fd = false;
    ~Impl() {
        stop = true;
        if (reader.joinable()) reader.join();
        if (own_fd) ::close(fd);
    }
    void read_loop() {
        std::string pending;
        char buf[512];
        while (!stop) {
            pollfd p{fd, POLLIN, 0};
            if (::poll(&p, 1, 100) <= 0) continue;
            const ssize_t n = ::read(fd, buf, sizeof buf);
            if (n <= 0) {
                if (n == 0 && !(p.revents & POLLHUP)) return;  // end of a regular file
                if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // FIFO writer gone
                continue;
            }
            pending.append(buf, size_t(n));
            if (pending.size() > 4096) pending.clear();  // a line that long is garbage
            for (size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
                std::istringstream ss(pending.substr(0, nl));
                double y, pch, r;
                char c1, c2;
                if (ss >> y >> c1 >> pch >> c2 >> r && c1 == ',' && c2 == ',' && YprDeg{y, pch, r}.is_finite()) {
                    std::lock_guard<std::mutex> lk(mu);
                    live = YprDeg{y, pch, r};
                } else {
                    ++rejected;
                }
            }
        }
    }
};

namespace {

cv::VideoCapture open_capture(const std::string& uri) {
    cv::VideoCapture cap;
    int index = -1;
    auto [p, ec] = std::from_chars(uri.data(), uri.data() + uri.size(), index);
    if (ec == std::errc() && p == uri.data() + uri.size())
        cap.open(index);
    else
        cap.open(uri);
    if (!cap.isOpened()) throw Error("video source", "cannot open '" + uri + "'");
    return cap;
}

Image to_image(const cv::Mat& m, int x0, int w) {
    if (m.type() != CV_8UC3) throw Error("video source", "frames must be 8-bit colour");
    Image img(w, m.rows, PixelFormat::Bgr8);
    for (int y = 0; y < m.rows; ++y) std::memcpy(img.row(y), m.ptr(y) + 3 * x0, img.row_bytes());
    return img;
}

}  // namespace

VideoSource::VideoSource(const VideoSourceConfig& cfg, TimeNs start) : impl_(std::make_unique<Impl>()), cfg_(cfg), start_(start), next_(start) {
    if (!(cfg_.fps > 0 && cfg_.fps <= 240)) throw Error("video source", "frame rate must be in (0, 240]");
    if (cfg_.left.empty()) throw Error("video source", "no left (or side-by-side) source given");
    if (cfg_.right.empty() != cfg_.side_by_side)
        throw Error("video source", "give a right source, or one side-by-side source");
    if (!cfg_.fixed.is_finite()) throw Error("video source", "fixed orientation is not finite");
    if (!cfg_.orientation_stream.empty()) {
        if (cfg_.orientation_stream == "-") {
            impl_->fd = 0;
        } else {
            impl_->fd = ::open(cfg_.orientation_stream.c_str(), O_RDONLY | O_NONBLOCK);
            impl_->own_fd = true;
        }
        if (impl_->fd < 0) throw Error("orientation stream " + cfg_.orientation_stream, "cannot open");
        impl_->reader = std::thread([I = impl_.get()] { I->read_loop(); });
    }
    impl_->left = open_capture(cfg_.left);
    if (!cfg_.side_by_side) impl_->right = open_capture(cfg_.right);
    if (!cfg_.orientation_csv.empty()) track_ = io::OrientationTrack::load(cfg_.orientation_csv);
}

VideoSource::~VideoSource() = default;

std::string VideoSource::name() const { return "video " + cfg_.left + (cfg_.side_by_side ? " (side by side)" : " + " + cfg_.right); }

std::uint64_t VideoSource::rejected_orientation_lines() const { return impl_->rejected; }

YprDeg VideoSource::orientation_at(TimeNs t) const {
    if (impl_->fd >= 0) {
        std::lock_guard<std::mutex> lk(impl_->mu);
        return impl_->live.value_or(cfg_.fixed);
    }
    return track_.empty() ? cfg_.fixed : track_.at(t);
}

void VideoSource::advance_to(TimeNs now, std::vector<StampedFrame>& frames, std::vector<EncoderSample>& states) {
    const TimeNs period = TimeNs(1e9 / cfg_.fps);
    while (!finished_ && next_ <= now) {
        cv::Mat l, r;
        if (!impl_->left.read(l) || (!cfg_.side_by_side && !impl_->right.read(r))) {
            if (cfg_.loop && !cfg_.live) {
                impl_->left.set(cv::CAP_PROP_POS_FRAMES, 0);
                if (!cfg_.side_by_side) impl_->right.set(cv::CAP_PROP_POS_FRAMES, 0);
                continue;
            }
            finished_ = true;
            break;
        }
        const TimeNs t = cfg_.live ? monotonic_now_ns() : next_;
        const YprDeg o = orientation_at(TimeNs(sequence_) * period);
        std::array<StampedFrame, 2> f;
        const int w = cfg_.side_by_side ? l.cols / 2 : l.cols;
        f[0].image = std::make_shared<Image>(to_image(l, 0, w));
        f[1].image = std::make_shared<Image>(cfg_.side_by_side ? to_image(l, w, w) : to_image(r, 0, r.cols));
        for (int e = 0; e < 2; ++e) {
            f[e].stamp = {Eye(e), sequence_, t, o};
            const auto& K = cfg_.cameras[e].intrinsics;
            if (f[e].image->width != K.width || f[e].image->height != K.height)
                throw Error("video source", "frames are " + std::to_string(f[e].image->width) + "x" +
                                                std::to_string(f[e].image->height) + " but the camera calibration says " +
                                                std::to_string(K.width) + "x" + std::to_string(K.height));
        }
        states.push_back({t, o});
        for (auto& e : f) frames.push_back(std::move(e));
        ++sequence_;
        next_ += period;
    }
}

}  // namespace panoview::robot
