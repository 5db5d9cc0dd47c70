#include "panoview/net/fec.hpp"

#include <cm256cc/cm256.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include "panoview/core/error.hpp"
#include "panoview/net/protocol.hpp"

namespace panoview::net {

namespace {

constexpr int kMaxBlocks = 256;  // the code's limit: originals + recovery blocks

// One codec for the process: its GF(256) tables are built once and only read afterwards,
// and each decode keeps its state on the stack, so threads may share it. cm256cc announces
// the table set-up on stderr without a newline (it would run into the next log line), so
// stderr is pointed at /dev/null while it builds them.
CM256& codec() {
    static CM256* const c = [] {
        std::fflush(stderr);
        const int saved = ::dup(2), null = ::open("/dev/null", O_WRONLY);
        if (saved >= 0 && null >= 0) ::dup2(null, 2);
        auto* made = new CM256;  // for the process's life: no destruction-order questions
        std::fflush(stderr);
        if (saved >= 0 && null >= 0) ::dup2(saved, 2);
        if (saved >= 0) ::close(saved);
        if (null >= 0) ::close(null);
        return made;
    }();
    if (!c->isInitialized()) throw Error("fec", "cm256 could not initialise its GF(256) tables");
    return *c;
}

}  // namespace

int fec_recovery_count(int n, double ratio) { return std::max(1, int(std::ceil(n * ratio - 1e-9))); }

int fec_group_count(int count, double ratio) {
    if (!(ratio > 0 && ratio <= kMaxFecRatio)) throw Error("fec", "redundancy ratio must be in (0, 1]");
    // The largest group whose fragments and recovery blocks fit the code.
    int n_max = kMaxBlocks - 1;
    while (n_max > 1 && n_max + fec_recovery_count(n_max, ratio) > kMaxBlocks) --n_max;
    return std::max(1, (count + n_max - 1) / n_max);
}

bool fec_layout_valid(std::uint32_t count, std::uint32_t total_size, std::uint32_t groups, std::uint32_t group,
                      std::uint32_t recovery_count) {
    if (count == 0 || total_size == 0 || groups == 0 || groups > count || group >= groups || recovery_count == 0)
        return false;
    // The fragments' count must be the one total_size gives, as for FrameFragment.
    if (std::uint64_t(count) * kMaxFragmentData < total_size || std::uint64_t(count - 1) * kMaxFragmentData >= total_size)
        return false;
    const int n = fec_group_size(int(count), int(groups), int(group));
    return n >= 1 && n + int(recovery_count) <= kMaxBlocks;
}

void fec_encode_group(const std::uint8_t* frame, int count, int groups, int g, int r, std::vector<std::uint8_t>& out) {
    const int n = fec_group_size(count, groups, g);
    CM256::cm256_block originals[kMaxBlocks];
    for (int p = 0; p < n; ++p) {
        originals[p].Block = const_cast<std::uint8_t*>(frame + std::size_t(g + p * groups) * kMaxFragmentData);
        originals[p].Index = std::uint8_t(p);
    }
    out.resize(std::size_t(r) * kMaxFragmentData);
    const CM256::cm256_encoder_params params{n, r, int(kMaxFragmentData)};
    if (codec().cm256_encode(params, originals, out.data()) != 0) throw Error("fec", "encoding a group failed");
}

bool fec_decode_group(std::uint8_t* frame, int count, int groups, int g, int r, const std::vector<bool>& have,
                      const std::vector<std::vector<std::uint8_t>>& recovery) {
    const int n = fec_group_size(count, groups, g);
    CM256::cm256_block blocks[kMaxBlocks];
    // The code rebuilds in place, into the recovery blocks it is given: copies, so that a
    // failed decode leaves everything as it was.
    std::vector<std::vector<std::uint8_t>> work;
    work.reserve(std::size_t(n));
    int k = 0;
    for (int p = 0; p < n; ++p) {
        const int i = g + p * groups;
        if (have[std::size_t(i)]) blocks[k++] = {frame + std::size_t(i) * kMaxFragmentData, std::uint8_t(p)};
    }
    if (k == n) return true;  // nothing missing
    for (int j = 0; j < r && k < n; ++j) {
        if (recovery[std::size_t(j)].size() != kMaxFragmentData) continue;
        work.push_back(recovery[std::size_t(j)]);
        blocks[k++] = {work.back().data(), std::uint8_t(n + j)};
    }
    if (k < n) return false;
    const CM256::cm256_encoder_params params{n, r, int(kMaxFragmentData)};
    if (codec().cm256_decode(params, blocks) != 0) return false;
    for (int b = 0; b < n; ++b) {
        const int i = g + int(blocks[b].Index) * groups;
        if (!have[std::size_t(i)]) std::memcpy(frame + std::size_t(i) * kMaxFragmentData, blocks[b].Block, kMaxFragmentData);
    }
    return true;
}

}  // namespace panoview::net
