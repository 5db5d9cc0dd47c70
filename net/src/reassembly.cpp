#include "panoview/net/reassembly.hpp"

#include <algorithm>
#include <cstring>

#include "panoview/net/fec.hpp"

namespace panoview::net {

void fragment_frame(const std::vector<std::uint8_t>& frame, std::uint32_t frame_id, const Header& base,
                    std::vector<std::vector<std::uint8_t>>& datagrams, double fec_ratio) {
    const std::size_t count = fragment_count(std::uint32_t(frame.size()));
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
    if (fec_ratio <= 0 || frame.empty()) return;
    // The recovery blocks follow the data: a receiver that lost nothing completes the frame
    // before they arrive and never waits for them.
    std::vector<std::uint8_t> padded(count * kMaxFragmentData, 0), blocks;
    std::memcpy(padded.data(), frame.data(), frame.size());
    const int groups = fec_group_count(int(count), fec_ratio);
    for (int g = 0; g < groups; ++g) {
        const int r = fec_recovery_count(fec_group_size(int(count), groups, g), fec_ratio);
        fec_encode_group(padded.data(), int(count), groups, g, r, blocks);
        for (int j = 0; j < r; ++j) {
            FrameRecovery rec;
            rec.frame_id = frame_id;
            rec.count = std::uint16_t(count);
            rec.total_size = std::uint32_t(frame.size());
            rec.groups = std::uint16_t(groups);
            rec.group = std::uint16_t(g);
            rec.index = std::uint8_t(j);
            rec.recovery_count = std::uint8_t(r);
            rec.data = blocks.data() + std::size_t(j) * kMaxFragmentData;
            rec.data_size = std::uint16_t(kMaxFragmentData);
            Header h = base;
            h.type = MsgType::FrameRecovery;
            datagrams.emplace_back();
            encode(h, rec, datagrams.back());
        }
    }
}

std::uint16_t fragment_count(std::uint32_t total_size) {
    return std::uint16_t(std::max<std::size_t>(1, (std::size_t(total_size) + kMaxFragmentData - 1) / kMaxFragmentData));
}

std::vector<Reassembler::Partial>::iterator Reassembler::find_or_start(std::uint32_t frame_id, std::uint32_t total_size,
                                                                       std::uint16_t count, TimeNs now) {
    auto it = std::find_if(partial_.begin(), partial_.end(), [&](const Partial& p) { return p.frame_id == frame_id; });
    if (it != partial_.end()) return it;
    if (int(partial_.size()) >= limits_.max_partial_frames) {
        // Memory stays bounded: the oldest partial frame makes room.
        auto oldest = std::min_element(partial_.begin(), partial_.end(), [](const Partial& a, const Partial& b) {
            return seq_newer(b.frame_id, a.frame_id);
        });
        if (seq_newer(oldest->frame_id, frame_id)) {
            ++counters_.stale;  // older than everything we hold: not worth a slot
            return partial_.end();
        }
        ended(oldest->count, std::uint16_t(oldest->count - oldest->received));
        partial_.erase(oldest);
        ++counters_.evicted;
    }
    Partial p;
    p.frame_id = frame_id;
    p.total_size = total_size;
    p.count = count;
    p.first_ns = now;
    p.data.resize(std::size_t(count) * kMaxFragmentData);
    p.have.assign(count, false);
    partial_.push_back(std::move(p));
    return partial_.end() - 1;
}

std::optional<std::vector<std::uint8_t>> Reassembler::add(const FrameFragment& f, TimeNs now) {
    expire(now);
    if (superseded(f.frame_id)) {
        if (Completed* c = completed_recently(f.frame_id)) {
            // Late, not lost (once per fragment: a duplicate is not a second one).
            if (f.index < c->have.size() && !c->have[f.index]) {
                c->have[f.index] = true;
                ++counters_.unneeded_fragments;
                if (!c->counted && c->missing > 0) --c->missing;
            } else {
                ++counters_.duplicate_fragments;
            }
        } else {
            ++counters_.stale;
        }
        return std::nullopt;
    }
    if (f.total_size > limits_.max_frame_bytes) {
        ++counters_.oversized;
        return std::nullopt;
    }
    if (f.count != fragment_count(f.total_size)) {
        ++counters_.inconsistent;  // (before anything is allocated for the count it claims)
        return std::nullopt;
    }
    auto it = find_or_start(f.frame_id, f.total_size, f.count, now);
    if (it == partial_.end()) return std::nullopt;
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
    ++p.received;
    if (p.groups) ++p.usable[f.index % p.groups];
    if (p.received == p.count || recoverable(p)) return complete(it, now);
    return std::nullopt;
}

std::optional<std::vector<std::uint8_t>> Reassembler::add(const FrameRecovery& r, TimeNs now) {
    expire(now);
    if (superseded(r.frame_id)) {
        // Blocks that follow a frame which arrived whole are the usual case on a clean link.
        ++(completed_recently(r.frame_id) ? counters_.unneeded_recovery : counters_.stale);
        return std::nullopt;
    }
    if (r.total_size > limits_.max_frame_bytes) {
        ++counters_.oversized;
        return std::nullopt;
    }
    if (!fec_layout_valid(r.count, r.total_size, r.groups, r.group, r.recovery_count)) {
        ++counters_.inconsistent;
        return std::nullopt;
    }
    auto it = find_or_start(r.frame_id, r.total_size, r.count, now);
    if (it == partial_.end()) return std::nullopt;
    Partial& p = *it;
    const bool layout_ok = p.total_size == r.total_size && p.count == r.count && r.index < r.recovery_count &&
                           r.data_size == kMaxFragmentData &&
                           (p.groups == 0 || (p.groups == r.groups && (p.recovery_count[r.group] == 0 ||
                                                                       p.recovery_count[r.group] == r.recovery_count)));
    if (!layout_ok) {
        ++counters_.inconsistent;
        partial_.erase(it);
        return std::nullopt;
    }
    if (p.groups == 0) {
        // The first block says how the frame is coded: count what each group already has.
        p.groups = r.groups;
        p.recovery_count.assign(p.groups, 0);
        p.usable.assign(p.groups, 0);
        p.recovery.resize(p.groups);
        for (std::size_t i = 0; i < p.count; ++i)
            if (p.have[i]) ++p.usable[i % p.groups];
    }
    if (p.recovery_count[r.group] == 0) {
        p.recovery_count[r.group] = r.recovery_count;
        p.recovery[r.group].resize(r.recovery_count);
    }
    auto& block = p.recovery[r.group][r.index];
    if (!block.empty()) {
        ++counters_.duplicate_fragments;
        return std::nullopt;
    }
    // A group needs no more blocks than it has fragments (memory: at most the frame again).
    const int n = fec_group_size(p.count, p.groups, r.group);
    if (p.usable[r.group] >= n) {
        ++counters_.unneeded_recovery;
        return std::nullopt;
    }
    block.assign(r.data, r.data + r.data_size);
    ++p.usable[r.group];
    if (recoverable(p)) return complete(it, now);
    return std::nullopt;
}

bool Reassembler::recoverable(const Partial& p) const {
    if (p.groups == 0) return false;
    for (int g = 0; g < p.groups; ++g)
        if (p.usable[std::size_t(g)] < fec_group_size(p.count, p.groups, g)) return false;
    return true;
}

std::optional<std::vector<std::uint8_t>> Reassembler::complete(std::vector<Partial>::iterator it, TimeNs now) {
    Partial& p = *it;
    if (p.received < p.count) {
        for (int g = 0; g < p.groups; ++g) {
            if (!fec_decode_group(p.data.data(), p.count, p.groups, g, p.recovery_count[std::size_t(g)], p.have,
                                  p.recovery[std::size_t(g)])) {
                ++counters_.inconsistent;  // the code refused what it was given: not a frame to trust
                partial_.erase(it);
                return std::nullopt;
            }
        }
        ++counters_.recovered;
        counters_.recovered_fragments += std::uint64_t(p.count - p.received);
    }
    std::vector<std::uint8_t> whole = std::move(p.data);
    whole.resize(p.total_size);
    last_first_ns_ = p.first_ns;
    newest_completed_[p.frame_id & 1] = p.frame_id;
    has_completed_[p.frame_id & 1] = true;
    Completed& slot = recent_[recent_count_++ % recent_.size()];
    if (recent_count_ > recent_.size()) count_completed(slot);  // the one it replaces, if not yet
    slot = {p.frame_id, p.count, std::uint16_t(p.count - p.received), now, false, std::move(p.have)};
    partial_.erase(it);
    // Partial frames of its stream older than the one just completed can only be delivered
    // late: drop.
    const auto before = partial_.size();
    auto old = [&](const Partial& q) { return superseded(q.frame_id); };
    for (const Partial& q : partial_)
        if (old(q)) ended(q.count, std::uint16_t(q.count - q.received));
    partial_.erase(std::remove_if(partial_.begin(), partial_.end(), old), partial_.end());
    counters_.stale += before - partial_.size();
    ++counters_.completed;
    return whole;
}

void Reassembler::ended(std::uint16_t count, std::uint16_t missing) {
    counters_.ended_fragments += count;
    counters_.missing_fragments += missing;
}

void Reassembler::count_completed(Completed& c) {
    if (c.counted) return;
    ended(c.count, c.missing);
    c.counted = true;
}

void Reassembler::expire(TimeNs now) {
    for (std::size_t i = 0; i < std::min(recent_count_, recent_.size()); ++i)
        if (now - recent_[i].at > kLateWindowNs) count_completed(recent_[i]);
    const auto before = partial_.size();
    auto too_old = [&](const Partial& p) { return now - p.first_ns > limits_.timeout_ns; };
    for (const Partial& p : partial_)
        if (too_old(p)) ended(p.count, std::uint16_t(p.count - p.received));
    partial_.erase(std::remove_if(partial_.begin(), partial_.end(), too_old), partial_.end());
    counters_.timed_out += before - partial_.size();
}

Reassembler::Completed* Reassembler::completed_recently(std::uint32_t frame_id) {
    const auto end = recent_.begin() + std::ptrdiff_t(std::min(recent_count_, recent_.size()));
    const auto it = std::find_if(recent_.begin(), end, [&](const Completed& c) { return c.frame_id == frame_id; });
    return it == end ? nullptr : &*it;
}

void Reassembler::reset() {
    partial_.clear();
    has_completed_[0] = has_completed_[1] = false;
    recent_count_ = 0;
}

}  // namespace panoview::net
