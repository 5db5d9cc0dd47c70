#include "panoview/net/link_emulator.hpp"

#include <cmath>
#include <string>

#include "panoview/core/error.hpp"

namespace panoview::net {

namespace {
// A datagram waiting longer than this for the bandwidth cap is tail-dropped, as a
// router queue would: the queue stays bounded whatever is offered.
constexpr TimeNs kMaxQueueingNs = 1'000'000'000;
}  // namespace

void LinkConfig::validate(const char* where) const {
    for (double v : {delay_ms, jitter_ms, loss, bandwidth_mbps})
        if (!std::isfinite(v) || v < 0) throw Error(where, "link settings must be finite and non-negative");
    if (loss > 1) throw Error(where, "loss is a probability (0..1)");
    if (delay_ms > 60'000 || jitter_ms > 60'000) throw Error(where, "delay and jitter must be below 60 s");
}

LinkEmulator::LinkEmulator(LinkConfig cfg, Deliver deliver) : cfg_(cfg), deliver_(std::move(deliver)), rng_(cfg.seed) {
    cfg_.validate("link emulator");
    if (!cfg_.pass_through()) thread_ = std::thread([this] { run(); });
}

LinkEmulator::~LinkEmulator() {
    {
        std::lock_guard<std::mutex> lk(mu_);
        stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
}

void LinkEmulator::submit(std::vector<std::uint8_t> d) {
    if (cfg_.pass_through()) {
        {
            std::lock_guard<std::mutex> lk(mu_);
            ++counters_.submitted;
            ++counters_.delivered;
        }
        deliver_(d);
        return;
    }
    std::unique_lock<std::mutex> lk(mu_);
    ++counters_.submitted;
    if (cfg_.loss > 0 && std::uniform_real_distribution<double>(0, 1)(rng_) < cfg_.loss) {
        ++counters_.lost;
        return;
    }
    const TimeNs now = monotonic_now_ns();
    TimeNs sent = now;
    if (cfg_.bandwidth_mbps > 0) {
        const TimeNs start = std::max(now, link_free_ns_);
        if (start - now > kMaxQueueingNs) {
            ++counters_.queue_dropped;
            return;
        }
        link_free_ns_ = start + TimeNs(double(d.size()) * 8.0 / (cfg_.bandwidth_mbps * 1e6) * 1e9);
        sent = link_free_ns_;
    }
    double delay = cfg_.delay_ms;
    if (cfg_.jitter_ms > 0) delay += std::normal_distribution<double>(0, cfg_.jitter_ms)(rng_);
    queue_.push({sent + ms_to_ns(std::max(0.0, delay)), order_++, std::move(d)});
    lk.unlock();
    cv_.notify_one();
}

void LinkEmulator::run() {
    std::unique_lock<std::mutex> lk(mu_);
    while (!stop_) {
        if (queue_.empty()) {
            cv_.wait(lk);
            continue;
        }
        const TimeNs due = queue_.top().due;
        const TimeNs now = monotonic_now_ns();
        if (due > now) {
            cv_.wait_for(lk, std::chrono::nanoseconds(due - now));
            continue;
        }
        Item it = std::move(const_cast<Item&>(queue_.top()));
        queue_.pop();
        ++counters_.delivered;
        lk.unlock();
        deliver_(it.data);
        lk.lock();
    }
}

LinkEmulator::Counters LinkEmulator::counters() const {
    std::lock_guard<std::mutex> lk(mu_);
    return counters_;
}

}  // namespace panoview::net
