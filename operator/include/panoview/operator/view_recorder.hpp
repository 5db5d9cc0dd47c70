#pragma once
// Writes pictures of the HMD view (a video through OpenCV's VideoWriter, or numbered PNGs)
// on its own thread, so encoding never costs the display loop a refresh. Its queue is
// bounded: when the writer falls behind, pictures are dropped and counted. A write that
// fails (full disk, unwritable directory) logs one clear error and stops the recording;
// the run goes on.
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "panoview/core/image.hpp"

namespace panoview::op {

class ViewRecorder {
public:
    struct Options {
        std::filesystem::path video;    ///< MJPG .avi; empty: PNGs in png_dir
        std::filesystem::path png_dir;  ///< view_NNNNNN.png (the display frame's index)
        double fps = 15;
        int width = 0, height = 0;
        std::size_t queue = 8;
        bool wait_when_full = false;  ///< offline (replays): wait for the writer, drop nothing
    };
    /// Throws panoview::Error when the video cannot be opened (a bad path is the caller's
    /// to fix before the run starts); later failures only stop the recording.
    explicit ViewRecorder(const Options& o);
    ~ViewRecorder();  ///< writes what is queued, then closes
    ViewRecorder(const ViewRecorder&) = delete;
    ViewRecorder& operator=(const ViewRecorder&) = delete;

    /// RGBA, top row first, of the configured size. Never blocks.
    void add(std::uint64_t index, Image rgba);
    std::uint64_t written() const;
    std::uint64_t dropped() const;
    /// Empty while healthy; the reason once recording stopped.
    std::string error() const;

private:
    void run();
    Options o_;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace panoview::op
