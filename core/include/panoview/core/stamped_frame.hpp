#pragma once
// One eye image as the robot captured it: the unit of work of the whole pipeline.
#include <cstdint>
#include <memory>
#include <vector>

#include "panoview/core/clock.hpp"
#include "panoview/core/depth.hpp"
#include "panoview/core/hmd_profile.hpp"
#include "panoview/core/image.hpp"
#include "panoview/core/orientation.hpp"

namespace panoview {

struct FrameStamp {
    Eye eye = Eye::Left;
    std::uint64_t sequence = 0;
    TimeNs capture_time_ns = 0;  ///< exposure time, on the operator's clock once synchronised
    YprDeg head;                 ///< head orientation at capture (encoder, interpolated)
};

/// When a frame passed the network stages, on the operator's clock; -1 where it did not
/// (a frame from a file or an in-process robot has none). The later stages (upload,
/// splice, display) are the operator's own bookkeeping.
struct FrameTimes {
    TimeNs send_ns = -1;     ///< robot sent it (mapped through the clock sync)
    TimeNs receive_ns = -1;  ///< its last fragment arrived
    TimeNs decoded_ns = -1;  ///< its pixels were decoded
};

/// The bytes a frame arrived as, kept for recording "exactly as received".
struct EncodedImage {
    enum class Codec { Jpeg, RawBgr };
    Codec codec = Codec::Jpeg;
    std::vector<std::uint8_t> bytes;
};

struct StampedFrame {
    FrameStamp stamp;
    std::shared_ptr<const Image> image;  ///< shared: queues and recorders hold it without copies
    FrameTimes times;
    std::shared_ptr<const EncodedImage> encoded;  ///< the wire bytes, when it came over a link
    /// The surface's range per pixel (docs/depth.md), when the robot side knows it (its
    /// stereo matcher, or the simulator's truth); none: the panorama's sphere.
    std::shared_ptr<const DepthImage> depth;
};

}  // namespace panoview
