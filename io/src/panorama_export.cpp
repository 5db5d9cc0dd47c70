#include "panoview/io/panorama_export.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "panoview/core/error.hpp"
#include "panoview/io/image_io.hpp"

namespace panoview::io {

namespace fs = std::filesystem;

Image top_bottom_stereo(const Image& l, const Image& r) {
    if (l.width != r.width || l.height != r.height || l.format != PixelFormat::Rgba8 || r.format != PixelFormat::Rgba8)
        throw Error("export", "both eyes' atlases must be RGBA of one size");
    Image out(l.width, l.height * 2, PixelFormat::Bgr8);
    auto copy = [&](const Image& src, int y0) {
        for (int y = 0; y < src.height; ++y) {
            const std::uint8_t* s = src.row(y);
            std::uint8_t* d = out.row(y0 + y);
            for (int x = 0; x < src.width; ++x) {  // RGBA -> BGR; unseen texels stay black
                d[3 * x + 0] = s[4 * x + 2];
                d[3 * x + 1] = s[4 * x + 1];
                d[3 * x + 2] = s[4 * x + 0];
            }
        }
    };
    copy(l, 0);
    copy(r, l.height);
    return out;
}

std::vector<std::uint8_t> jpeg_with_gpano_xmp(const std::vector<std::uint8_t>& jpeg, int w, int h, bool tb) {
    if (jpeg.size() < 4 || jpeg[0] != 0xFF || jpeg[1] != 0xD8) throw Error("export", "not a JPEG stream");
    // GPano describes the whole picture as one equirectangular sphere; for a top-bottom
    // stereo file each half is a sphere, so the full pano is the upper half's size and
    // players that know stereo take the layout from the "_TB" in the file name.
    const int pw = w, ph = tb ? h / 2 : h;
    std::string xmp =
        "<?xpacket begin=\"\xEF\xBB\xBF\" id=\"W5M0MpCehiHzreSzNTczkc9d\"?>"
        "<x:xmpmeta xmlns:x=\"adobe:ns:meta/\"><rdf:RDF xmlns:rdf=\"http://www.w3.org/1999/02/22-rdf-syntax-ns#\">"
        "<rdf:Description rdf:about=\"\" xmlns:GPano=\"http://ns.google.com/photos/1.0/panorama/\""
        " GPano:ProjectionType=\"equirectangular\" GPano:UsePanoramaViewer=\"True\""
        " GPano:FullPanoWidthPixels=\"" + std::to_string(pw) + "\" GPano:FullPanoHeightPixels=\"" + std::to_string(ph) +
        "\" GPano:CroppedAreaImageWidthPixels=\"" + std::to_string(pw) + "\" GPano:CroppedAreaImageHeightPixels=\"" +
        std::to_string(ph) + "\" GPano:CroppedAreaLeftPixels=\"0\" GPano:CroppedAreaTopPixels=\"0\""
        " GPano:InitialViewHeadingDegrees=\"180\"/></rdf:RDF></x:xmpmeta><?xpacket end=\"w\"?>";
    static const char kNs[] = "http://ns.adobe.com/xap/1.0/";
    const std::size_t payload = sizeof kNs + xmp.size();  // the namespace's NUL included
    if (payload + 2 > 0xFFFF) throw Error("export", "XMP packet too large for one APP1 segment");
    std::vector<std::uint8_t> out(jpeg.begin(), jpeg.begin() + 2);
    out.push_back(0xFF);
    out.push_back(0xE1);
    out.push_back(std::uint8_t((payload + 2) >> 8));
    out.push_back(std::uint8_t((payload + 2) & 0xFF));
    out.insert(out.end(), kNs, kNs + sizeof kNs);
    out.insert(out.end(), xmp.begin(), xmp.end());
    out.insert(out.end(), jpeg.begin() + 2, jpeg.end());
    return out;
}

namespace {

void write_bytes(const fs::path& p, const std::vector<std::uint8_t>& b) {
    std::ofstream f(p, std::ios::binary);
    f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
    if (!f) throw Error("export", "cannot write " + p.string());
}

}  // namespace

ExportResult export_panorama(const fs::path& dir, const std::array<AtlasExport, 2>& eyes, TimeNs reference_ns,
                             double radius_m, int quality) {
    ExportResult res;
    // Checked before anything is written: a half-written export is worse than none.
    if (eyes[0].rgba.width != eyes[1].rgba.width || eyes[0].rgba.height != eyes[1].rgba.height)
        throw Error("export", "both eyes' atlases must be RGBA of one size");
    for (const AtlasExport& a : eyes)
        if (a.rgba.format != PixelFormat::Rgba8 || a.stamps.size() != std::size_t(a.rgba.width) * a.rgba.height * 2)
            throw Error("export", "atlas and stamps disagree in size");
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error("export", "cannot create " + dir.string() + ": " + ec.message());
    for (int e = 0; e < 2; ++e) {
        const AtlasExport& a = eyes[e];
        const int W = a.rgba.width, H = a.rgba.height;
        const std::string name = std::string("atlas_") + eye_name(Eye(e));
        const fs::path png = dir / (name + ".png"), age_png = dir / (name + "_age.png"), js = dir / (name + ".json");
        write_image(png, a.rgba);
        // Age in ms at 16 bits (65534 = that old or older); 65535 = never seen.
        cv::Mat age(H, W, CV_16UC1);
        std::uint64_t seen = 0;
        TimeNs oldest = -1, newest = -1;
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::size_t i = 2 * (std::size_t(y) * W + x);
                const TimeNs t = TimeNs(std::uint64_t(a.stamps[i]) | (std::uint64_t(a.stamps[i + 1]) << 32));
                std::uint16_t v = 65535;
                if (t > 0) {
                    ++seen;
                    oldest = oldest < 0 ? t : std::min(oldest, t);
                    newest = std::max(newest, t);
                    v = std::uint16_t(std::clamp<double>(ns_to_ms(reference_ns - t), 0.0, 65534.0));
                }
                age.at<std::uint16_t>(y, x) = v;
            }
        if (!cv::imwrite(age_png.string(), age)) throw Error("export", "cannot write " + age_png.string());
        res.coverage[e] = double(seen) / (double(W) * H);
        nlohmann::json j;
        j["eye"] = eye_name(Eye(e));
        j["image"] = png.filename().string();
        j["projection"] = {
            {"type", "equirectangular"},
            {"width_px", W},
            {"height_px", H},
            {"longitude_deg_at_left_edge", 180.0},
            {"longitude_deg_at_right_edge", -180.0},
            {"latitude_deg_at_top_edge", 90.0},
            {"latitude_deg_at_bottom_edge", -90.0},
            {"column", "u = W * (0.5 - lon / 360), pixel centres at u = x + 0.5"},
            {"row", "v = H * (0.5 - lat / 180), pixel centres at v = y + 0.5"},
            {"axes", "lon positive to the left, lat positive up, lon 0 = the robot's straight ahead (docs/frames.md)"},
            {"sphere_radius_m", radius_m}};
        j["angular_extent_deg"] = {{"horizontal", 360.0}, {"vertical", 180.0}};
        j["coverage"] = res.coverage[e];
        j["alpha"] = "coverage: 0 never seen, 255 fully covered";
        j["age"] = {{"image", age_png.filename().string()},
                    {"units", "ms before reference_time_ns, 16-bit"},
                    {"saturated", 65534},
                    {"never_seen", 65535},
                    {"reference_time_ns", reference_ns},
                    {"oldest_capture_ns", oldest},
                    {"newest_capture_ns", newest}};
        std::ofstream(js) << j.dump(2) << '\n';
        if (!fs::exists(js)) throw Error("export", "cannot write " + js.string());
        res.files.insert(res.files.end(), {png, age_png, js});
    }
    const Image tb = top_bottom_stereo(eyes[0].rgba, eyes[1].rgba);
    std::vector<std::uint8_t> jpg;
    cv::Mat m(tb.height, tb.width, CV_8UC3, const_cast<std::uint8_t*>(tb.pixels.data()));
    if (!cv::imencode(".jpg", m, jpg, {cv::IMWRITE_JPEG_QUALITY, quality})) throw Error("export", "JPEG encoding failed");
    const fs::path stereo = dir / "panorama_360_TB.jpg";
    write_bytes(stereo, jpeg_with_gpano_xmp(jpg, tb.width, tb.height, true));
    res.files.push_back(stereo);
    // A mono sphere of the left eye for viewers without stereo.
    std::vector<std::uint8_t> mono;
    cv::Mat left(eyes[0].rgba.height, eyes[0].rgba.width, CV_8UC4, const_cast<std::uint8_t*>(eyes[0].rgba.pixels.data())),
        left_bgr;
    cv::cvtColor(left, left_bgr, cv::COLOR_RGBA2BGR);
    if (!cv::imencode(".jpg", left_bgr, mono, {cv::IMWRITE_JPEG_QUALITY, quality}))
        throw Error("export", "JPEG encoding failed");
    const fs::path mono_path = dir / "panorama_360_left.jpg";
    write_bytes(mono_path, jpeg_with_gpano_xmp(mono, left_bgr.cols, left_bgr.rows, false));
    res.files.push_back(mono_path);
    return res;
}

}  // namespace panoview::io
