#include "panoview/io/frame_index.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "panoview/core/error.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    const auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    std::istringstream ss(line);
    while (std::getline(ss, cur, ',')) out.push_back(trim(cur));
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

const char* kColumns[] = {"eye", "capture_time_ns", "yaw_deg", "pitch_deg", "roll_deg", "image"};

}  // namespace

std::vector<FrameRecord> read_frame_index(const fs::path& index_csv, const HeadLimits& lim,
                                          std::vector<std::string>* problems) {
    const std::string file = index_csv.string();
    std::ifstream in(index_csv);
    if (!in) throw Error("frame index " + file, "cannot open");
    const fs::path dir = index_csv.parent_path();
    std::map<std::string, size_t> col;
    std::vector<FrameRecord> out;
    std::string raw;
    int line_no = 0;
    std::map<int, std::uint64_t> seq;
    while (std::getline(in, raw)) {
        ++line_no;
        const std::string line = trim(raw);
        if (line.empty() || line[0] == '#') continue;
        const std::string where = file + ":" + std::to_string(line_no);
        const auto cells = split(line);
        if (col.empty()) {
            for (size_t i = 0; i < cells.size(); ++i) col[cells[i]] = i;
            for (const char* c : kColumns)
                if (!col.count(c))
                    throw Error(where, std::string("header lacks column '") + c +
                                           "' (expected eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image)");
            continue;
        }
        try {
        if (cells.size() != col.size())
            throw Error(where, "has " + std::to_string(cells.size()) + " columns, the header has " +
                                   std::to_string(col.size()));
        auto cell = [&](const char* name) -> const std::string& { return cells[col[name]]; };
        auto number = [&](const char* name) {
            const std::string& s = cell(name);
            double v = 0;
            auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
            if (ec != std::errc() || p != s.data() + s.size())
                throw Error(where, std::string(name) + " '" + s + "' is not a number");
            if (!std::isfinite(v)) throw Error(where, std::string(name) + " is NaN or inf");
            return v;
        };
        FrameRecord r;
        r.line = line_no;
        const std::string& eye = cell("eye");
        if (eye == "left")
            r.stamp.eye = Eye::Left;
        else if (eye == "right")
            r.stamp.eye = Eye::Right;
        else
            throw Error(where, "eye '" + eye + "' must be left or right");
        {
            const std::string& s = cell("capture_time_ns");
            std::int64_t t = 0;
            auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), t);
            if (ec != std::errc() || p != s.data() + s.size() || t < 0)
                throw Error(where, "capture_time_ns '" + s + "' is not a non-negative integer");
            r.stamp.capture_time_ns = t;
        }
        r.stamp.head = {number("yaw_deg"), number("pitch_deg"), number("roll_deg")};
        auto check_range = [&](const char* name, double v, double lo, double hi) {
            if (v < lo || v > hi) {
                std::ostringstream m;
                m << name << " " << v << " is outside [" << lo << ", " << hi << "]";
                throw Error(where, m.str());
            }
        };
        check_range("yaw_deg", r.stamp.head.yaw, lim.yaw_min, lim.yaw_max);
        check_range("pitch_deg", r.stamp.head.pitch, lim.pitch_min, lim.pitch_max);
        check_range("roll_deg", r.stamp.head.roll, lim.roll_min, lim.roll_max);
        const std::string& img = cell("image");
        if (img.empty()) throw Error(where, "image path is empty");
        r.image = fs::path(img).is_absolute() ? fs::path(img) : dir / img;
        auto integer = [&](const char* name, std::int64_t lo) -> std::optional<std::int64_t> {
            if (!col.count(name)) return std::nullopt;
            const std::string& s = cell(name);
            std::int64_t v = 0;
            auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
            if (ec != std::errc() || p != s.data() + s.size() || v < lo)
                throw Error(where, std::string(name) + " '" + s + "' is not an integer >= " + std::to_string(lo));
            return v;
        };
        const int e = static_cast<int>(r.stamp.eye);
        r.stamp.sequence = seq[e]++;
        if (const auto v = integer("sequence", 0)) r.stamp.sequence = std::uint64_t(*v);
        if (const auto v = integer("send_ns", -1)) r.times.send_ns = *v;
        if (const auto v = integer("receive_ns", -1)) r.times.receive_ns = *v;
        if (const auto v = integer("decoded_ns", -1)) r.times.decoded_ns = *v;
        if (const auto v = integer("display_index", -1)) r.display_index = *v;
        out.push_back(std::move(r));
        } catch (const Error& err) {
            if (!problems) throw;
            problems->push_back(err.what());
        }
    }
    if (col.empty()) throw Error("frame index " + file, "is empty (no header line)");
    return out;
}

std::string frame_index_header(bool extended) {
    return extended ? "eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image,sequence,send_ns,receive_ns,decoded_ns,"
                      "display_index\n"
                    : "eye,capture_time_ns,yaw_deg,pitch_deg,roll_deg,image\n";
}

std::string frame_index_line(const FrameRecord& r, const fs::path& dir, bool extended) {
    std::ostringstream out;
    out.precision(17);
    out << eye_name(r.stamp.eye) << ',' << r.stamp.capture_time_ns << ',' << r.stamp.head.yaw << ','
        << r.stamp.head.pitch << ',' << r.stamp.head.roll << ','
        << (r.image.is_absolute() ? fs::relative(r.image, dir) : r.image).string();
    if (extended)
        out << ',' << r.stamp.sequence << ',' << r.times.send_ns << ',' << r.times.receive_ns << ','
            << r.times.decoded_ns << ',' << r.display_index;
    out << '\n';
    return out.str();
}

void write_frame_index(const fs::path& index_csv, const std::vector<FrameRecord>& records, bool extended) {
    std::ofstream out(index_csv);
    if (!out) throw Error("frame index " + index_csv.string(), "cannot write");
    out << frame_index_header(extended);
    const fs::path dir = index_csv.parent_path();
    for (const auto& r : records) out << frame_index_line(r, dir, extended);
    if (!out) throw Error("frame index " + index_csv.string(), "write failed");
}

}  // namespace panoview::io
