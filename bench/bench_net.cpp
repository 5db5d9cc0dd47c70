// Network stages: JPEG encode and decode per eye frame (640x480 and 1920x1080), fragmenting
// and reassembling a stereo pair with and without error correction, and the loopback
// latency from capture stamp to decoded frame through both endpoints.
// Run: build/bench/panoview_bench_net  (see docs/performance.md)
#include <benchmark/benchmark.h>

#include <string>
#include <thread>

#include "panoview/net/endpoints.hpp"
#include "panoview/net/jpeg_codec.hpp"
#include "panoview/net/reassembly.hpp"
#include "bandwidth.hpp"
#include "bench_data.hpp"

using namespace panoview;

namespace {

const std::string kAssets = bench::asset_dir();

// Real content: a demo eye frame, and a 1920x1080 crop of the demo world panorama.
Image frame_of_size(int w) {
    net::JpegCodec codec;
    if (w == 640) return codec.read_file(kAssets + "/demo/frames/left_000.jpg", PixelFormat::Bgr8);
    const Image world = codec.read_file(kAssets + "/demo/world.jpg", PixelFormat::Bgr8);
    Image out(1920, 1080, PixelFormat::Bgr8);
    for (int y = 0; y < 1080; ++y) std::copy_n(world.row(y + 400) + 3 * 1000, out.row_bytes(), out.row(y));
    return out;
}

void BM_JpegEncode(benchmark::State& st) {
    const Image img = frame_of_size(int(st.range(0)));
    net::JpegCodec c;
    std::vector<std::uint8_t> out;
    const bench::StageTimer timer;
    for (auto _ : st) c.encode(img, 85, out);
    st.counters["bytes/frame"] = double(out.size());
    timer.report(st, double(img.pixels.size() + out.size()));  // at least: read the frame, write the JPEG
}
BENCHMARK(BM_JpegEncode)->Arg(640)->Arg(1920)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_JpegDecode(benchmark::State& st) {
    const Image img = frame_of_size(int(st.range(0)));
    net::JpegCodec c;
    std::vector<std::uint8_t> jpg;
    c.encode(img, 85, jpg);
    const bench::StageTimer timer;
    // Arg 1: into BGR (3 B per pixel) or RGBA (4 B, what the operator decodes to: the
    // texture's own layout, so its upload is a plain copy).
    const PixelFormat fmt = st.range(1) ? PixelFormat::Rgba8 : PixelFormat::Bgr8;
    for (auto _ : st) benchmark::DoNotOptimize(c.decode(jpg.data(), jpg.size(), img.width, img.height, fmt));
    // At least: read the JPEG, write the frame.
    timer.report(st, double(jpg.size()) + double(img.width) * img.height * bytes_per_pixel(fmt));
}
BENCHMARK(BM_JpegDecode)->ArgsProduct({{640, 1920}, {0, 1}})->ArgNames({"", "rgba"})->Unit(benchmark::kMillisecond)->UseRealTime();

// One stereo pair's frame message as the robot sends it: two JPEG eyes of the demo.
std::vector<std::uint8_t> stereo_pair_message() {
    net::JpegCodec c;
    const Image img = frame_of_size(640);
    net::FrameMessage m;
    for (int e = 0; e < 2; ++e) {
        net::EncodedEye eye;
        eye.stamp = {Eye(e), 1, 1000, {0, 0, 0}};
        eye.encoding = net::ImageEncoding::Jpeg;
        eye.width = std::uint16_t(img.width);
        eye.height = std::uint16_t(img.height);
        c.encode(img, 85, eye.data);
        m.eyes.push_back(std::move(eye));
    }
    std::vector<std::uint8_t> out;
    net::encode_frame(m, out);
    return out;
}

// Fragmenting one stereo pair, with recovery blocks at a tenth (arg 10) or a quarter (25)
// of its fragments, or none (0): what error correction adds to the robot's send.
void BM_FragmentStereoPair(benchmark::State& st) {
    const auto msg = stereo_pair_message();
    const double ratio = double(st.range(0)) / 100;
    std::vector<std::vector<std::uint8_t>> dg;
    const bench::StageTimer timer;
    for (auto _ : st) net::fragment_frame(msg, 1, net::Header{}, dg, ratio);
    st.counters["datagrams"] = double(dg.size());
    st.counters["data_fragments"] = double(net::fragment_count(std::uint32_t(msg.size())));
    timer.report(st, double(msg.size()) * (1 + ratio) * 2);  // at least: read the message, write the datagrams
}
BENCHMARK(BM_FragmentStereoPair)->Arg(0)->Arg(10)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();

// Reassembling that pair with as many data fragments lost as it has recovery blocks (the
// most a decode ever rebuilds), against reassembling it whole (arg 0).
void BM_RebuildStereoPair(benchmark::State& st) {
    const auto msg = stereo_pair_message();
    const double ratio = double(st.range(0)) / 100;
    std::vector<std::vector<std::uint8_t>> dg;
    net::fragment_frame(msg, 1, net::Header{}, dg, ratio);
    const std::size_t count = net::fragment_count(std::uint32_t(msg.size()));
    std::vector<net::Message> parts;
    for (std::size_t i = 0; i < dg.size(); ++i) {
        if (i < dg.size() - count && ratio > 0) continue;  // lose the first (datagrams - count) data fragments
        net::Header h;
        net::Message m;
        if (net::decode(dg[i].data(), dg[i].size(), h, m) != net::DecodeStatus::Ok) st.SkipWithError("decode");
        parts.push_back(m);
    }
    std::uint32_t id = 0;
    const bench::StageTimer timer;
    for (auto _ : st) {
        net::Reassembler r;
        ++id;
        std::optional<std::vector<std::uint8_t>> whole;
        for (auto m : parts) {
            if (auto* f = std::get_if<net::FrameFragment>(&m)) f->frame_id = id, whole = r.add(*f, 0);
            if (auto* b = std::get_if<net::FrameRecovery>(&m)) b->frame_id = id, whole = r.add(*b, 0);
        }
        if (!whole || whole->size() != msg.size()) st.SkipWithError("not rebuilt");
    }
    st.counters["rebuilt_fragments"] = double(dg.size() - count);
    timer.report(st, double(msg.size()) * 2);
}
BENCHMARK(BM_RebuildStereoPair)->Arg(0)->Arg(10)->Arg(25)->Unit(benchmark::kMillisecond)->UseRealTime();

// One stereo pair from capture stamp to both eyes decoded on the operator, over loopback.
void BM_LoopbackCaptureToDecoded(benchmark::State& st) {
    net::RobotEndpoint::Config rc;
    rc.host = "127.0.0.1";
    rc.port = 0;
    rc.description.limits = HeadLimits::icub();
    for (auto& c : rc.description.cameras) c.intrinsics = CameraIntrinsics::ideal(640, 480, 60);
    net::RobotEndpoint robot(rc);
    net::OperatorEndpoint::Config oc;
    oc.host = "127.0.0.1";
    oc.port = robot.port();
    net::OperatorEndpoint op(oc);
    if (!op.wait_connected(5'000'000'000)) {
        st.SkipWithError("no connection");
        return;
    }
    while (!robot.operator_connected()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    auto img = std::make_shared<Image>(frame_of_size(640));
    std::uint64_t seq = 0;
    for (auto _ : st) {
        StampedFrame l, r;
        l.stamp = {Eye::Left, seq, monotonic_now_ns(), {0, 0, 0}};
        l.image = img;
        r.stamp = {Eye::Right, seq, l.stamp.capture_time_ns, {0, 0, 0}};
        r.image = img;
        ++seq;
        robot.send_frame(l);
        robot.send_frame(r);
        std::size_t got = 0;
        while (got < 2) {
            op.wait_for_frames(100'000'000);
            got += op.take_frames().size();
        }
    }
    // The snapshot is kept: channel() points into it.
    const net::EndpointStats stats = op.stats();
    const auto* f = stats.channel("frames");
    if (!f || !f->latency.count("capture->decoded")) {
        st.SkipWithError("no capture->decoded latency recorded");
        return;
    }
    const auto& s = f->latency.at("capture->decoded");
    st.counters["p50_ms"] = s.p50_ms;
    st.counters["p95_ms"] = s.p95_ms;
}
BENCHMARK(BM_LoopbackCaptureToDecoded)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(200);

}  // namespace

int main(int argc, char** argv) { return bench::run_benchmarks(argc, argv, "panoview_bench_net"); }
