#pragma once
// Built-in link emulation for one direction: one-way delay, jitter, random loss and a
// bandwidth cap, applied to datagrams before they reach the socket. With everything at
// zero it is a pass-through (delivered on the caller's thread, no copy, no thread).
// docs/network.md shows the same with Linux tc netem.
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <queue>
#include <random>
#include <thread>
#include <vector>

#include "panoview/core/clock.hpp"

namespace panoview::net {

struct LinkConfig {
    double delay_ms = 0;        ///< mean one-way delay
    double jitter_ms = 0;       ///< standard deviation of the delay (normal, cut at 0)
    double loss = 0;            ///< probability a datagram is lost, 0..1
    double bandwidth_mbps = 0;  ///< serialisation rate cap; 0 = unlimited
    std::uint64_t seed = 1;
    bool pass_through() const { return delay_ms == 0 && jitter_ms == 0 && loss == 0 && bandwidth_mbps == 0; }
    void validate(const char* where) const;
};

class LinkEmulator {
public:
    using Deliver = std::function<void(const std::vector<std::uint8_t>&)>;
    struct Counters {
        std::uint64_t submitted = 0, lost = 0, queue_dropped = 0, delivered = 0;
    };
    LinkEmulator(LinkConfig cfg, Deliver deliver);
    ~LinkEmulator();
    LinkEmulator(const LinkEmulator&) = delete;
    LinkEmulator& operator=(const LinkEmulator&) = delete;

    void submit(std::vector<std::uint8_t> datagram);
    Counters counters() const;

private:
    struct Item {
        TimeNs due;
        std::uint64_t order;
        std::vector<std::uint8_t> data;
        bool operator>(const Item& o) const { return due != o.due ? due > o.due : order > o.order; }
    };
    void run();
    LinkConfig cfg_;
    Deliver deliver_;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue_;
    std::mt19937_64 rng_;
    TimeNs link_free_ns_ = 0;
    std::uint64_t order_ = 0;
    Counters counters_;
    bool stop_ = false;
    std::thread thread_;
};

}  // namespace panoview::net
