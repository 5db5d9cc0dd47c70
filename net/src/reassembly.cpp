#include "panoview/net/reassembly.hpp"

#include <algorithm>
#include <cstring>

namespace panoview::net {

void fragment_frame(const std::vector<std::uint8_t>& frame, std::uint32_t frame_id, const Header& base,
                    std::vector<std::vector<std::uint8_t>>& datagrams) {
    const std::size_t count = std::max<std::size_t>(1, (frame.size() + kMaxFragmentData - 1) / kMaxFragmentData);
    datagrams.resize(count);
    for (std::size_t i = 0; i < count; ++i) {
        FrameFragment f;
        f.frame_id = frame_id;
        f.index = std::uint16_t(i);
        f.count = std::uint16_t(count);
        f.total_size = std::uint32_t(frame.size());
        f.offset = std::uint32_t(i * kMaxFragmentData);
        f.data = frame.data() + f.offset;
        f.data_size = std::uint16_t(std::min(kMaxFragmentData, frame.size() - f.offset));
        Header h = base;
        h.type = MsgType::FrameFragment;
        encode(h, f, datagrams[i]);
    }
}

std::optional<std::vector<std::uint8_t>> Reassembler::add(const FrameFragment& f, TimeNs now) {
    expire(now);
    if (has_completed_ && !seq_newer(f.frame_id, newest_completed_)) {
        ++counters_.stale;
        return std::nullopt;
    }
    if (f.total_size > limits_.max_frame_bytes) {
        ++counters_.oversized;
        return std::nullopt;
    }
    auto it = std::find_if(partial_.begin(), partial_.end(), [&](const Partial& p) { return p.frame_id == f.frame_id; });
    if (it == partial_.end()) {
        if (int(partial_.size()) >= limits_.max_partial_frames) {
            // Memory stays bounded: the oldest partial frame makes room.
            auto oldest = std::min_element(partial_.begin(), partial_.end(), [](const Partial& a, const Partial& b) {
                return seq_newer(b.frame_id, a.frame_id);
            });
            if (seq_newer(oldest->frame_id, f.frame_id)) {
                ++counters_.stale;  // older than everything we hold: not worth a slot
                return std::nullopt;
            }
            partial_.erase(oldest);
            ++counters_.evicted;
        }
        Partial p;
        p.frame_id = f.frame_id;
        p.total_size = f.total_size;
        p.count = f.count;
        p.first_ns = now;
        p.data.resize(f.total_size);
        p.have.assign(f.count, false);
        partial_.push_back(std::move(p));
        it = partial_.end() - 1;
    }
    Partial& p = *it;
    if (p.total_size != f.total_size || p.count != f.count ||
        f.offset != std::uint64_t(f.index) * kMaxFragmentData ||
        (f.index + 1 < f.count && f.data_size != kMaxFragmentData) ||
        (f.index + 1 == f.count && std::uint64_t(f.offset) + f.data_size != f.total_size)) {
        ++counters_.inconsistent;
        partial_.erase(it);  // a frame with contradicting fragments cannot be trusted
        return std::nullopt;
    }
    if (p.have[f.index]) {
        ++counters_.duplicate_fragments;
        return std::nullopt;
    }
    std::memcpy(p.data.data() + f.offset, f.data, f.data_size);
    p.have[f.index] = true;
    if (++p.received < p.count) return std::nullopt;

    std::vector<std::uint8_t> whole = std::move(p.data);
    newest_completed_ = p.frame_id;
    has_completed_ = true;
    partial_.erase(it);
    // Partial frames older than the one just completed can only be delivered late: drop.
    const auto before = partial_.size();
    partial_.erase(std::remove_if(partial_.begin(), partial_.end(),
                                  [&](const Partial& q) { return !seq_newer(q.frame_id, newest_completed_); }),
                   partial_.end());
    counters_.stale += before - partial_.size();
    ++counters_.completed;
    return whole;
}

void Reassembler::expire(TimeNs now) {
    const auto before = partial_.size();
    partial_.erase(std::remove_if(partial_.begin(), partial_.end(),
                                  [&](const Partial& p) { return now - p.first_ns > limits_.timeout_ns; }),
                   partial_.end());
    counters_.timed_out += before - partial_.size();
}

void Reassembler::reset() {
    partial_.clear();
    has_completed_ = false;
}

}  // namespace panoview::net
