#pragma once
// A teleoperation run kept as data (docs/recording.md): a plain directory that is also a
// frame directory `panoview render` reads, extended.
//
//   recording.json   format, version, what ran (robot description, HMD, configuration)
//   left.yaml right.yaml   the cameras (OpenCV calibration files)
//   hmd.json         the HMD profile used (when there was one)
//   index.csv        one line per eye frame (the frame-index format plus recording columns)
//   frames/          the images exactly as received: JPEG bytes as they came off the wire
//   head_states.csv  time_ns,yaw_deg,pitch_deg,roll_deg       (the robot's encoders)
//   hmd_poses.csv    display_index,time_ns,yaw_deg,pitch_deg,roll_deg,mode
//   commands.csv     sampled_ns,yaw_deg,pitch_deg,roll_deg    (head commands sent)
//   clock.csv        time_ns,offset_ns,rtt_ns,valid           (clock-sync estimates)
// Every time is on the operator's clock (integer ns).
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/stamped_frame.hpp"
#include "panoview/io/frame_index.hpp"

namespace panoview::io {

constexpr int kRecordingVersion = 1;

/// Writes a recording on its own thread: callers (the display loop) only queue. A write
/// that fails (full disk, a directory gone) logs one clear error naming the file, stops the
/// recording and leaves the run alone. Frames beyond `max_queued_frames` waiting are
/// dropped and counted rather than blocking the caller.
class RecordingWriter {
public:
    struct Options {
        std::filesystem::path dir;
        std::array<CameraModel, 2> cameras;
        std::string meta_json = "{}";           ///< goes into recording.json as "run"
        /// Written to hmd.json (the headset's numbers, from a file or from the device itself).
        std::optional<HmdDescription> hmd;
        std::size_t max_queued_frames = 256;
    };
    /// Throws panoview::Error when the directory cannot be created or written at all.
    explicit RecordingWriter(const Options& o);
    ~RecordingWriter();  ///< writes what is queued, closes every file
    RecordingWriter(const RecordingWriter&) = delete;
    RecordingWriter& operator=(const RecordingWriter&) = delete;

    void frame(const StampedFrame& f, std::int64_t display_index);
    void head_state(TimeNs t, const YprDeg& ypr);
    void hmd_pose(std::uint64_t display_index, TimeNs t, const YprDeg& ypr, bool direct);
    void command(TimeNs sampled_ns, const YprDeg& target);
    void clock(TimeNs t, TimeNs offset_ns, TimeNs rtt_ns, bool valid);

    /// Blocks until everything queued so far is on disk (tests, end of run).
    void flush();
    std::uint64_t frames_written() const;
    std::uint64_t frames_dropped() const;
    std::string error() const;  ///< empty while recording

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

struct TimedYpr {
    TimeNs time_ns = 0;
    YprDeg ypr;
};

struct HmdSample {
    std::uint64_t display_index = 0;
    TimeNs time_ns = 0;
    YprDeg ypr;
    bool direct = false;
};

/// A recording read back. Damage is reported, not fatal: bad lines, missing images and
/// a truncated tail go to `problems` ("FILE:LINE: what") and the good part loads. Only a
/// recording without its index or cameras throws.
struct Recording {
    std::filesystem::path dir;
    std::array<CameraModel, 2> cameras;
    std::optional<HmdProfile> hmd;
    std::string meta_json = "{}";
    std::vector<FrameRecord> frames;  ///< index order, frames whose image file is missing dropped
    std::vector<TimedYpr> head_states, commands;
    std::vector<HmdSample> hmd_poses;
    std::vector<std::string> problems;

    static Recording load(const std::filesystem::path& dir);
    /// Decodes one frame's image (throws panoview::Error naming the file).
    static StampedFrame load_frame(const FrameRecord& r);
};

}  // namespace panoview::io
