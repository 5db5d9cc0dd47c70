#include "panoview/io/recording.hpp"

#include <spdlog/spdlog.h>

#include <charconv>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <variant>

#include "panoview/core/error.hpp"
#include "panoview/io/camera_yaml.hpp"
#include "panoview/io/hmd_profile_json.hpp"
#include "panoview/io/image_io.hpp"
#include "panoview/io/json_file.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

// ---- Writer ------------------------------------------------------------------------

namespace {

struct FrameItem {
    StampedFrame f;
    std::int64_t display_index;
};
struct LineItem {
    int file;  ///< index into Impl::csv
    std::string text;
};
using Item = std::variant<FrameItem, LineItem>;

enum CsvFile { kHeadStates, kHmdPoses, kCommands, kClock, kCsvCount };
const char* kCsvNames[kCsvCount] = {"head_states.csv", "hmd_poses.csv", "commands.csv", "clock.csv"};
const char* kCsvHeaders[kCsvCount] = {"time_ns,yaw_deg,pitch_deg,roll_deg\n",
                                      "display_index,time_ns,yaw_deg,pitch_deg,roll_deg,mode\n",
                                      "sampled_ns,yaw_deg,pitch_deg,roll_deg\n", "time_ns,offset_ns,rtt_ns,valid\n"};

std::string ypr_csv(const YprDeg& y) {
    char b[96];
    std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", y.yaw, y.pitch, y.roll);  // exact: replays must match
    return b;
}

}  // namespace

struct RecordingWriter::Impl {
    Options o;
    std::ofstream index;
    std::ofstream csv[kCsvCount];
    mutable std::mutex mu;
    std::condition_variable cv, idle;
    std::deque<Item> queue;
    std::size_t queued_frames = 0;
    bool busy = false, stopping = false;
    std::uint64_t written = 0, dropped = 0;
    std::string error;
    std::thread thread;

    void fail(const std::string& why) {
        std::lock_guard<std::mutex> lk(mu);
        if (!error.empty()) return;
        error = why;
        for (const auto& it : queue) dropped += std::holds_alternative<FrameItem>(it);
        queue.clear();
        queued_frames = 0;
        spdlog::error("recording {}: {}; recording stopped, the run goes on", o.dir.string(), why);
    }

    void write(FrameItem& it) {
        const StampedFrame& f = it.f;
        char name[64];
        const bool jpeg = f.encoded && f.encoded->codec == EncodedImage::Codec::Jpeg;
        std::snprintf(name, sizeof name, "frames/%s_%08llu.%s", eye_name(f.stamp.eye),
                      static_cast<unsigned long long>(f.stamp.sequence), jpeg ? "jpg" : "png");
        const fs::path file = o.dir / name;
        if (jpeg) {
            // The bytes as they came off the wire: no re-encoding, no loss.
            std::FILE* fp = std::fopen(file.c_str(), "wb");
            if (!fp) throw Error("recording", "cannot create " + file.string());
            const std::size_t n = std::fwrite(f.encoded->bytes.data(), 1, f.encoded->bytes.size(), fp);
            const bool closed = std::fclose(fp) == 0;
            if (n != f.encoded->bytes.size() || !closed)
                throw Error("recording", "cannot write " + file.string() + " (disk full?)");
        } else {
            if (!f.image) throw Error("recording", "a frame without pixels");
            write_image(file, *f.image);  // raw frames: lossless PNG
        }
        FrameRecord r;
        r.stamp = f.stamp;
        r.image = name;
        r.times = f.times;
        r.display_index = it.display_index;
        index << frame_index_line(r, o.dir, true);
        index.flush();  // the index never names an image that is not on disk
        if (!index) throw Error("recording", "cannot write " + (o.dir / "index.csv").string() + " (disk full?)");
    }

    void run() {
        std::unique_lock<std::mutex> lk(mu);
        while (true) {
            cv.wait(lk, [&] { return stopping || !queue.empty(); });
            if (queue.empty()) return;
            Item it = std::move(queue.front());
            queue.pop_front();
            const bool is_frame = std::holds_alternative<FrameItem>(it);
            if (is_frame) --queued_frames;
            busy = true;
            lk.unlock();
            try {
                if (auto* fr = std::get_if<FrameItem>(&it)) {
                    write(*fr);
                } else {
                    auto& l = std::get<LineItem>(it);
                    csv[l.file] << l.text;
                    if (!csv[l.file]) throw Error("recording", std::string("cannot write ") + kCsvNames[l.file]);
                }
                if (is_frame) {
                    std::lock_guard<std::mutex> g(mu);
                    ++written;
                }
            } catch (const std::exception& e) {
                fail(e.what());
            }
            lk.lock();
            busy = false;
            if (queue.empty()) idle.notify_all();
        }
    }

    void push(Item it) {
        std::lock_guard<std::mutex> lk(mu);
        if (!error.empty()) return;
        if (std::holds_alternative<FrameItem>(it)) {
            if (queued_frames >= o.max_queued_frames) {
                ++dropped;  // the disk is behind: never block the display loop
                return;
            }
            ++queued_frames;
        }
        queue.push_back(std::move(it));
        cv.notify_all();
    }
};

RecordingWriter::RecordingWriter(const Options& o) : impl_(std::make_unique<Impl>()) {
    Impl& I = *impl_;
    I.o = o;
    const std::string where = "recording " + o.dir.string();
    std::error_code ec;
    fs::create_directories(o.dir / "frames", ec);
    if (ec) throw Error(where, "cannot create the directory: " + ec.message());
    save_camera_yaml(o.dir / "left.yaml", o.cameras[0]);
    save_camera_yaml(o.dir / "right.yaml", o.cameras[1]);
    if (o.hmd) save_hmd_description(o.dir / "hmd.json", *o.hmd);
    nlohmann::json meta;
    meta["format"] = "panoview-recording";
    meta["version"] = kRecordingVersion;
    meta["clock"] = "operator CLOCK_MONOTONIC, integer nanoseconds";
    try {
        meta["run"] = nlohmann::json::parse(o.meta_json);
    } catch (const nlohmann::json::exception& e) {
        throw Error(where, std::string("run description is not JSON: ") + e.what());
    }
    std::ofstream(o.dir / "recording.json") << meta.dump(2) << '\n';
    I.index.open(o.dir / "index.csv");
    I.index << frame_index_header(true);
    for (int i = 0; i < kCsvCount; ++i) {
        I.csv[i].open(o.dir / kCsvNames[i]);
        I.csv[i] << kCsvHeaders[i];
    }
    if (!I.index) throw Error(where, "cannot write index.csv");
    I.thread = std::thread([this] { impl_->run(); });
}

RecordingWriter::~RecordingWriter() {
    {
        std::lock_guard<std::mutex> lk(impl_->mu);
        impl_->stopping = true;
    }
    impl_->cv.notify_all();
    impl_->thread.join();
}

void RecordingWriter::frame(const StampedFrame& f, std::int64_t display_index) {
    impl_->push(FrameItem{f, display_index});
}
void RecordingWriter::head_state(TimeNs t, const YprDeg& y) {
    impl_->push(LineItem{kHeadStates, std::to_string(t) + ',' + ypr_csv(y) + '\n'});
}
void RecordingWriter::hmd_pose(std::uint64_t index, TimeNs t, const YprDeg& y, bool direct) {
    impl_->push(LineItem{kHmdPoses, std::to_string(index) + ',' + std::to_string(t) + ',' + ypr_csv(y) + ',' +
                                        (direct ? "direct" : "panoramic") + '\n'});
}
void RecordingWriter::command(TimeNs t, const YprDeg& y) {
    impl_->push(LineItem{kCommands, std::to_string(t) + ',' + ypr_csv(y) + '\n'});
}
void RecordingWriter::clock(TimeNs t, TimeNs offset, TimeNs rtt, bool valid) {
    impl_->push(LineItem{kClock, std::to_string(t) + ',' + std::to_string(offset) + ',' + std::to_string(rtt) + ',' +
                                     (valid ? "1" : "0") + '\n'});
}

void RecordingWriter::flush() {
    std::unique_lock<std::mutex> lk(impl_->mu);
    impl_->idle.wait(lk, [&] { return impl_->queue.empty() && !impl_->busy; });
    for (auto& c : impl_->csv) c.flush();
}

std::uint64_t RecordingWriter::frames_written() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->written;
}
std::uint64_t RecordingWriter::frames_dropped() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->dropped;
}
std::string RecordingWriter::error() const {
    std::lock_guard<std::mutex> lk(impl_->mu);
    return impl_->error;
}

// ---- Reader ------------------------------------------------------------------------

namespace {

std::vector<std::string> split_csv(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    std::istringstream ss(line);
    while (std::getline(ss, cur, ',')) out.push_back(cur);
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

template <class T>
bool parse(const std::string& s, T& v) {
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    return ec == std::errc() && p == s.data() + s.size();
}

// Reads a numeric CSV with a header; each good row goes to `row` (cells already split).
// Bad rows are reported with file and line and skipped. A missing file is not a problem
// (older or imported recordings may lack it) unless `required`.
template <class F>
void read_rows(const fs::path& file, std::size_t columns, std::vector<std::string>& problems, F row) {
    std::ifstream in(file);
    if (!in) return;
    std::string line;
    int n = 0;
    bool header = true;
    while (std::getline(in, line)) {
        ++n;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        if (header) {
            header = false;
            continue;
        }
        const auto cells = split_csv(line);
        const std::string where = file.string() + ":" + std::to_string(n);
        if (cells.size() != columns) {
            problems.push_back(where + ": has " + std::to_string(cells.size()) + " columns, expected " +
                               std::to_string(columns));
            continue;
        }
        try {
            row(cells, where);
        } catch (const Error& e) {
            problems.push_back(e.what());
        }
    }
}

YprDeg ypr_cells(const std::vector<std::string>& c, std::size_t first, const std::string& where) {
    YprDeg y;
    double* v[3] = {&y.yaw, &y.pitch, &y.roll};
    for (int i = 0; i < 3; ++i)
        if (!parse(c[first + i], *v[i]) || !std::isfinite(*v[i]))
            throw Error(where, "'" + c[first + i] + "' is not a finite angle");
    return y;
}

TimeNs time_cell(const std::string& s, const std::string& where) {
    TimeNs t = 0;
    if (!parse(s, t)) throw Error(where, "'" + s + "' is not an integer time");
    return t;
}

}  // namespace

Recording Recording::load(const fs::path& dir) {
    Recording r;
    r.dir = dir;
    const std::string where = "recording " + dir.string();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error(where, "is not a directory");
    if (!fs::exists(dir / "index.csv", ec)) throw Error(where, "has no index.csv");
    r.cameras = {load_camera_yaml(dir / "left.yaml"), load_camera_yaml(dir / "right.yaml")};
    if (fs::exists(dir / "hmd.json", ec)) r.hmd = load_hmd_profile(dir / "hmd.json");
    if (fs::exists(dir / "recording.json", ec)) {
        const auto j = read_json(dir / "recording.json", "recording");
        if (j.value("format", "") != "panoview-recording")
            r.problems.push_back((dir / "recording.json").string() + ": not a panoview recording description");
        else if (j.value("version", 0) > kRecordingVersion)
            r.problems.push_back((dir / "recording.json").string() + ": version " + std::to_string(j.value("version", 0)) +
                                 " is newer than this panoview reads (" + std::to_string(kRecordingVersion) + ")");
        if (j.contains("run")) r.meta_json = j["run"].dump();
    }
    for (auto& f : read_frame_index(dir / "index.csv", {}, &r.problems)) {
        if (!fs::is_regular_file(f.image, ec)) {
            r.problems.push_back((dir / "index.csv").string() + ":" + std::to_string(f.line) + ": image " +
                                 f.image.string() + " is missing");
            continue;
        }
        r.frames.push_back(std::move(f));
    }
    read_rows(dir / "head_states.csv", 4, r.problems, [&](const auto& c, const std::string& w) {
        r.head_states.push_back({time_cell(c[0], w), ypr_cells(c, 1, w)});
    });
    read_rows(dir / "commands.csv", 4, r.problems, [&](const auto& c, const std::string& w) {
        r.commands.push_back({time_cell(c[0], w), ypr_cells(c, 1, w)});
    });
    read_rows(dir / "hmd_poses.csv", 6, r.problems, [&](const auto& c, const std::string& w) {
        HmdSample s;
        std::uint64_t idx = 0;
        if (!parse(c[0], idx)) throw Error(w, "'" + c[0] + "' is not a display index");
        s.display_index = idx;
        s.time_ns = time_cell(c[1], w);
        s.ypr = ypr_cells(c, 2, w);
        if (c[5] != "direct" && c[5] != "panoramic") throw Error(w, "mode '" + c[5] + "' is not direct or panoramic");
        s.direct = c[5] == "direct";
        if (!r.hmd_poses.empty() && s.display_index <= r.hmd_poses.back().display_index)
            throw Error(w, "display index " + c[0] + " does not increase");
        r.hmd_poses.push_back(s);
    });
    return r;
}

StampedFrame Recording::load_frame(const FrameRecord& rec) {
    StampedFrame f;
    f.stamp = rec.stamp;
    f.times = rec.times;
    f.image = std::make_shared<Image>(read_image(rec.image));
    return f;
}

}  // namespace panoview::io
