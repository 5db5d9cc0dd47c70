// The latency log's bookkeeping on records with known times: every stage's series, the
// paper's Δt1/Δt2/Δt3, both modes' perceived latency, the CSV lines and the summaries.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "panoview/operator/latency.hpp"

using namespace panoview;
using namespace panoview::op;

namespace {
constexpr TimeNs kMs = 1'000'000;

double p50(const LatencyLog& log, const std::string& name) {
    const auto it = log.series().find(name);
    return it == log.series().end() ? -1 : it->second.summary().p50;
}
}  // namespace

TEST(LatencyLog, EyeFrameStagesAndThePapersDeltas) {
    std::ostringstream eye_csv;
    LatencyLog log(&eye_csv, nullptr);
    EyeFrameLatency f;
    f.eye = Eye::Right;
    f.sequence = 7;
    f.capture_ns = 1000 * kMs;
    f.send_ns = 1010 * kMs;
    f.receive_ns = 1060 * kMs;
    f.decoded_ns = 1065 * kMs;
    f.uploaded_ns = 1070 * kMs;
    f.spliced_ns = 1075 * kMs;
    f.displayed_ns = 1090 * kMs;
    f.display_index = 42;
    log.eye_frame(f);
    EXPECT_DOUBLE_EQ(p50(log, "dt2"), 60);
    EXPECT_DOUBLE_EQ(p50(log, "dt3"), 30);
    EXPECT_DOUBLE_EQ(p50(log, "capture->send"), 10);
    EXPECT_DOUBLE_EQ(p50(log, "send->receive"), 50);
    EXPECT_DOUBLE_EQ(p50(log, "spliced->displayed"), 15);
    EXPECT_DOUBLE_EQ(p50(log, "capture->displayed"), 90);
    // A stage it never passed (a frame from a file: no network times) is left out.
    EyeFrameLatency local;
    local.capture_ns = 0;
    local.spliced_ns = 5 * kMs;
    local.displayed_ns = 20 * kMs;
    log.eye_frame(local);
    EXPECT_EQ(log.series().at("dt2").summary().count, 1u);
    EXPECT_EQ(log.series().at("capture->displayed").summary().count, 2u);
    std::istringstream lines(eye_csv.str());
    std::string header, first;
    std::getline(lines, header);
    std::getline(lines, first);
    EXPECT_EQ(header.rfind("eye,sequence,capture_ns", 0), 0u) << header;
    EXPECT_EQ(first, "right,7,1000000000,1010000000,1060000000,1065000000,1070000000,1075000000,1090000000,42,60,30");
}

TEST(LatencyLog, PerceivedLatencyOfEachMode) {
    std::ostringstream display_csv;
    LatencyLog log(nullptr, &display_csv);
    // Panoramic: the view turns with the head, so it is the motion-to-photon time.
    DisplayLatency pano;
    pano.pose_ns = 100 * kMs;
    pano.rendered_ns = 105 * kMs;
    pano.presented_ns = 112 * kMs;
    pano.newest_capture_ns = {20 * kMs, -1};
    log.display(pano);
    EXPECT_DOUBLE_EQ(p50(log, "motion-to-photon"), 12);
    EXPECT_DOUBLE_EQ(p50(log, "perceived panoramic"), 12);
    EXPECT_DOUBLE_EQ(p50(log, "content age left"), 92);
    EXPECT_EQ(log.series().count("content age right"), 0u);
    // Direct: the head-locked image shows where the operator looked Δt1 before capture.
    DisplayLatency direct = pano;
    direct.direct = true;
    direct.dt1_ms = 250;
    log.display(direct);
    EXPECT_DOUBLE_EQ(p50(log, "perceived direct"), 92 + 250);
    // Before any Δt1 estimate it cannot be known: not counted.
    DisplayLatency unknown = direct;
    unknown.dt1_ms = -1;
    EXPECT_LT(unknown.perceived_ms(), 0);
    log.display(unknown);
    EXPECT_EQ(log.series().at("perceived direct").summary().count, 1u);
    // Prediction and the view error at photon, where known.
    DisplayLatency predicted = pano;
    predicted.predicted_ms = 14;
    predicted.photon_error_deg = 0.25;
    log.display(predicted);
    EXPECT_DOUBLE_EQ(p50(log, "prediction"), 14);
    EXPECT_DOUBLE_EQ(log.angles().at("view error at photon").summary().p50, 0.25);
    // One CSV line per record after the header.
    std::size_t n = 0;
    for (char c : display_csv.str()) n += c == '\n';
    EXPECT_EQ(n, 5u);
}

TEST(LatencyLog, CommandsGiveDeltaT1AndTheSummariesCarryEverything) {
    LatencyLog log;
    log.command(0, 40 * kMs, 300 * kMs);
    log.command(10 * kMs, 50 * kMs, 330 * kMs);
    EXPECT_DOUBLE_EQ(log.series().at("dt1").summary().mean, 310);
    EXPECT_DOUBLE_EQ(log.series().at("dt1 applied").summary().mean, 40);
    log.lost("GPU mark never completed");
    log.lost("GPU mark never completed");
    EXPECT_EQ(log.lost().at("GPU mark never completed"), 2u);
    const auto j = nlohmann::json::parse(log.summary_json());
    EXPECT_EQ(j["latency_ms"]["dt1"]["count"].get<int>(), 2);
    EXPECT_DOUBLE_EQ(j["latency_ms"]["dt1"]["mean"].get<double>(), 310);
    EXPECT_EQ(j["lost"]["GPU mark never completed"].get<int>(), 2);
    const std::string text = log.format_summary();
    EXPECT_NE(text.find("dt1 applied"), std::string::npos) << text;
    EXPECT_NE(text.find("2 records lost: GPU mark never completed"), std::string::npos) << text;
    EXPECT_GT(log.recent("dt1"), 0);
    EXPECT_EQ(log.recent("no such series"), -1);
}
