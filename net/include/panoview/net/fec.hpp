#pragma once
// Forward error correction for frame fragments: a lossy link loses a frame whenever it
// loses any one of its 25-200 datagrams (1 % datagram loss already costs a third of the
// frames), and a retransmission would arrive a round trip late. So the robot adds recovery
// blocks, computed with a Cauchy MDS erasure code over GF(256) (Debian's cm256cc), from
// which the operator rebuilds lost fragments.
//
// Layout (docs/protocol.md, FrameRecovery): a frame's `count` data fragments, each
// kMaxFragmentData bytes (the last zero-padded), are dealt round-robin into `groups`
// groups, fragment i into group i % groups at position i / groups, so a burst of losses
// spreads over the groups. A group of n fragments gets r = ceil(n * ratio) recovery
// blocks, and any n of its n + r blocks rebuild it. The code works on at most 256 blocks,
// so a frame has as many groups as keep each group's n + r within that.
#include <cstdint>
#include <vector>

namespace panoview::net {

/// Redundancy ratios accepted: recovery blocks per data fragment.
constexpr double kMaxFecRatio = 1.0;

/// Groups for `count` data fragments at `ratio` (0 < ratio <= kMaxFecRatio).
int fec_group_count(int count, double ratio);
/// Data fragments in group `g` of `groups`.
inline int fec_group_size(int count, int groups, int g) { return (count - g + groups - 1) / groups; }
/// Recovery blocks for a group of `n` data fragments.
int fec_recovery_count(int n, double ratio);
/// Whether a recovery block's layout fields describe a codable group (the decoder's check,
/// so a peer's numbers never index outside the frame or past the code's 256 blocks).
bool fec_layout_valid(std::uint32_t count, std::uint32_t total_size, std::uint32_t groups, std::uint32_t group,
                      std::uint32_t recovery_count);

/// Recovery blocks of group `g`: `frame_padded` holds the frame message padded with zeros to
/// count * kMaxFragmentData bytes; `out` receives recovery_count blocks end to end.
void fec_encode_group(const std::uint8_t* frame_padded, int count, int groups, int g, int recovery_count,
                      std::vector<std::uint8_t>& out);

/// Rebuilds the missing data fragments of group `g` in `frame_padded` from the fragments
/// present (`have`, per data fragment) and recovery blocks (`recovery[j]` is block j of the
/// group, empty when not received). Needs as many blocks as the group has fragments;
/// returns false (and changes nothing) when there are fewer or the code fails.
bool fec_decode_group(std::uint8_t* frame_padded, int count, int groups, int g, int recovery_count,
                      const std::vector<bool>& have, const std::vector<std::vector<std::uint8_t>>& recovery);

}  // namespace panoview::net
