#pragma once
// Frames over UDP: split into datagram-sized fragments, reassembled with bounded memory.
// A lost fragment loses that frame only; a frame older than the newest completed one of
// its stream is stale and dropped rather than delivered late. A frame id's lowest bit
// names its stream (panoview's robot: the eye, each eye's ids stepping by 2), so that one
// eye's frame completing first, as jitter allows, does not make the other eye's stale.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/net/protocol.hpp"

namespace panoview::net {

/// Serial-number comparison (RFC 1982) so 32-bit ids and sequence numbers may wrap.
inline bool seq_newer(std::uint32_t a, std::uint32_t b) { return a != b && std::uint32_t(a - b) < 0x80000000u; }

/// Newest-wins filter for one channel: accepts a sequence number only if it is newer than
/// every one accepted before (duplicates, reordered and replayed packets are refused).
class NewestWins {
public:
    bool accept(std::uint32_t seq) {
        if (has_ && !seq_newer(seq, last_)) return false;
        has_ = true;
        last_ = seq;
        return true;
    }
    void reset() { has_ = false; }

private:
    bool has_ = false;
    std::uint32_t last_ = 0;
};

/// How many FrameFragments carry a frame message of `total_size` bytes (at least one).
std::uint16_t fragment_count(std::uint32_t total_size);

/// Splits one encoded frame message into FrameFragment datagrams (header included),
/// followed, when fec_ratio > 0, by its FrameRecovery datagrams (net/fec.hpp).
void fragment_frame(const std::vector<std::uint8_t>& frame, std::uint32_t frame_id, const Header& base,
                    std::vector<std::vector<std::uint8_t>>& datagrams, double fec_ratio = 0);

class Reassembler {
public:
    struct Limits {
        int max_partial_frames = 8;        ///< frames being assembled at once (both streams)
        TimeNs timeout_ns = 500'000'000;   ///< a partial frame older than this is dropped
        /// Set from the robot description at connect (two raw eyes); bounds memory at
        /// max_partial_frames x max_frame_bytes whatever a peer claims.
        std::size_t max_frame_bytes = 8u << 20;
    };
    struct Counters {
        std::uint64_t completed = 0, stale = 0, duplicate_fragments = 0, inconsistent = 0, evicted = 0,
                      timed_out = 0, oversized = 0;
        std::uint64_t recovered = 0;            ///< frames completed with recovery blocks
        std::uint64_t recovered_fragments = 0;  ///< data fragments rebuilt
        std::uint64_t unneeded_recovery = 0;    ///< recovery blocks of a frame already complete
        /// Data fragments of a frame already complete (rebuilt before they came: jitter
        /// reorders datagrams), not of a frame lost; `stale` counts those.
        std::uint64_t unneeded_fragments = 0;
        /// Data fragments of the frames that ended, and of those the ones lost: for a frame
        /// given up (evicted, timed out, superseded), not there when it was; for a frame
        /// completed, not there kLateWindowNs after (error correction completes frames
        /// before their late fragments, which are not lost). What the robot sizes its
        /// recovery blocks by; a completed frame is counted once that window has passed.
        std::uint64_t ended_fragments = 0, missing_fragments = 0;
    };

    Reassembler() : Reassembler(Limits{}) {}
    explicit Reassembler(Limits l) : limits_(l) {}

    /// Feeds one fragment received at `now_ns`. Returns the whole frame message when this
    /// fragment completes it.
    std::optional<std::vector<std::uint8_t>> add(const FrameFragment& f, TimeNs now_ns);
    /// Feeds one recovery block; returns the whole frame when it lets the frame complete.
    std::optional<std::vector<std::uint8_t>> add(const FrameRecovery& r, TimeNs now_ns);
    /// Drops partial frames that have waited too long.
    void expire(TimeNs now_ns);
    void reset();
    const Counters& counters() const { return counters_; }
    std::size_t partial_frames() const { return partial_.size(); }
    /// When the first datagram of the frame completed last arrived: its one-way delay,
    /// without the frame's own serialisation, is what tells a queue on the path.
    TimeNs last_completed_first_ns() const { return last_first_ns_; }
    /// How long after its completion a frame's late fragments still count as late, not lost.
    static constexpr TimeNs kLateWindowNs = 250'000'000;

private:
    struct Partial {
        std::uint32_t frame_id = 0;
        std::uint32_t total_size = 0;
        std::uint16_t count = 0, received = 0;
        TimeNs first_ns = 0;
        std::vector<std::uint8_t> data;  ///< count * kMaxFragmentData: the last fragment zero-padded
        std::vector<bool> have;
        // Forward error correction, once a recovery block has said how the frame is coded.
        std::uint16_t groups = 0;
        std::vector<std::uint8_t> recovery_count;        ///< per group
        std::vector<std::uint16_t> usable;               ///< per group: data fragments + recovery blocks held
        std::vector<std::vector<std::vector<std::uint8_t>>> recovery;  ///< per group, per block (empty: none)
    };
    std::vector<Partial>::iterator find_or_start(std::uint32_t frame_id, std::uint32_t total_size, std::uint16_t count,
                                                 TimeNs now);
    bool recoverable(const Partial& p) const;
    std::optional<std::vector<std::uint8_t>> complete(std::vector<Partial>::iterator it, TimeNs now);
    Limits limits_;
    Counters counters_;
    std::vector<Partial> partial_;
    struct Completed {
        std::uint32_t frame_id = 0;
        std::uint16_t count = 0, missing = 0;  ///< data fragments; of them not come yet
        TimeNs at = 0;
        bool counted = false;  ///< in ended/missing_fragments already
        std::vector<bool> have;  ///< data fragments come (the partial frame's, moved)
    };
    Completed* completed_recently(std::uint32_t frame_id);
    void ended(std::uint16_t count, std::uint16_t missing);
    void count_completed(Completed& c);
    bool has_completed_[2] = {false, false};  ///< per stream (the frame id's lowest bit)
    std::array<Completed, 8> recent_{};  ///< the last frames completed (ring)
    std::size_t recent_count_ = 0;
    TimeNs last_first_ns_ = 0;
    std::uint32_t newest_completed_[2] = {0, 0};
    /// Not newer than the newest completed frame of its stream.
    bool superseded(std::uint32_t frame_id) const {
        const int s = int(frame_id & 1);
        return has_completed_[s] && !seq_newer(frame_id, newest_completed_[s]);
    }
};

}  // namespace panoview::net
