#pragma once
// panoview's wire protocol, version 1 (docs/protocol.md): pure encode/decode, no sockets.
// Every message starts with the same 20-byte big-endian header; UDP datagrams carry one
// message each, TCP carries a stream of them. Decoders validate everything (lengths,
// counts, sizes, finiteness, ranges) and report why a message was refused.
#include <array>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "panoview/core/camera_model.hpp"
#include "panoview/core/clock.hpp"
#include "panoview/core/head_limits.hpp"
#include "panoview/core/stamped_frame.hpp"

namespace panoview::net {

constexpr std::uint32_t kMagic = 0x504E5657;  // "PNVW"
constexpr std::uint16_t kProtocolVersion = 1;
constexpr std::size_t kHeaderSize = 20;
/// Largest UDP datagram panoview sends: below a 1500-byte Ethernet MTU minus IP/UDP headers.
constexpr std::size_t kMaxDatagram = 1400;
constexpr std::size_t kMaxFragmentData = kMaxDatagram - kHeaderSize - 16;
/// Largest reassembled frame message (two 4K raw eyes fit; anything larger is refused).
constexpr std::size_t kMaxFrameBytes = 64u << 20;
constexpr int kMaxImageSide = 8192;
/// Largest TCP message (the robot description is a few hundred bytes).
constexpr std::size_t kMaxControlMessage = 64u << 10;

enum class MsgType : std::uint8_t {
    Hello = 1,             // TCP, operator -> robot
    RobotDescription = 2,  // TCP, robot -> operator
    Control = 3,           // TCP, operator -> robot
    FrameFragment = 16,    // UDP, robot -> operator
    HeadState = 17,        // UDP, robot -> operator
    HeadCommand = 18,      // UDP, operator -> robot
    ClockPing = 19,        // UDP, operator -> robot
    ClockPong = 20,        // UDP, robot -> operator
    CommandEcho = 21,      // UDP, robot -> operator
    FrameRecovery = 22,    // UDP, robot -> operator
    ReceiverReport = 23,   // UDP, operator -> robot
};
const char* msg_type_name(MsgType t);

struct Header {
    MsgType type = MsgType::Hello;
    std::uint8_t flags = 0;
    std::uint32_t length = 0;   ///< payload bytes after the header
    std::uint32_t session = 0;  ///< chosen by the robot per connection; 0 before it
    std::uint32_t seq = 0;      ///< per message type and sender, newest wins
};

struct Hello {
    std::uint16_t udp_port = 0;  ///< where the operator receives datagrams
    std::string name;
};

struct RobotDescription {
    std::uint16_t udp_port = 0;  ///< where the robot receives datagrams
    std::string robot_name;
    HeadLimits limits;
    std::array<CameraModel, 2> cameras;
    double frame_rate_hz = 30;
    double encoder_rate_hz = 100;
};

/// Operator -> robot: start, stop, warm-up, recentre. Robot -> operator: warm-up done (the
/// sweep ended and control passes to the operator).
enum class ControlCommand : std::uint8_t { Start = 1, Stop = 2, WarmUp = 3, Recenter = 4, WarmUpDone = 5 };
struct Control {
    ControlCommand command = ControlCommand::Start;
};

struct FrameFragment {
    std::uint32_t frame_id = 0;
    std::uint16_t index = 0, count = 0;
    std::uint32_t total_size = 0;  ///< bytes of the whole frame message
    std::uint32_t offset = 0;      ///< of this fragment's data in it
    const std::uint8_t* data = nullptr;
    std::uint16_t data_size = 0;
};

/// A recovery block for a frame's fragments (forward error correction, net/fec.hpp): the
/// frame's data fragments are dealt round-robin into `groups` groups (fragment i into
/// group i % groups), and each group gets `recovery_count` blocks computed from its
/// fragments; any `recovery_count` of a group's fragments may be lost and the frame still
/// completes. `data` is always kMaxFragmentData bytes (the frame's last fragment counts as
/// zero-padded to that size).
struct FrameRecovery {
    std::uint32_t frame_id = 0;
    std::uint16_t count = 0;       ///< the frame's data fragments
    std::uint32_t total_size = 0;  ///< bytes of the whole frame message
    std::uint16_t groups = 0, group = 0;
    std::uint8_t index = 0, recovery_count = 0;  ///< this block of the group's recovery_count
    const std::uint8_t* data = nullptr;
    std::uint16_t data_size = 0;
};

struct HeadState {
    TimeNs time_ns = 0;  ///< encoder sample time, robot clock
    YprDeg ypr;
};

struct HeadCommand {
    TimeNs operator_time_ns = 0;
    YprDeg target;
};

struct ClockPing {
    TimeNs t1 = 0;  ///< operator clock, at send
};
struct ClockPong {
    TimeNs t1 = 0, t2 = 0, t3 = 0;  ///< echoed; robot clock at receive; robot clock at send
};

/// The robot's answer to a head command, for Δt1 (command to head motion): the command's
/// own operator time echoed, when the robot applied it and when its head first stood
/// within the tolerance of the (guarded) target, both on the robot's clock.
struct CommandEcho {
    TimeNs operator_time_ns = 0;  ///< HeadCommand::operator_time_ns, echoed
    TimeNs applied_ns = 0;        ///< robot clock: the command went to the head
    TimeNs reached_ns = 0;        ///< robot clock: the head's encoders reached its target
};

/// What arrived of the frames over the last interval, for the robot's send rate
/// (net/rate_control.hpp).
struct ReceiverReport {
    std::uint64_t bytes = 0;            ///< frame datagrams' bytes received in the interval
    TimeNs interval_ns = 0;
    /// Smallest, over the interval's frames, of the operator's clock at the frame's first
    /// datagram minus the robot's send stamp (robot clock): a one-way delay plus the clocks'
    /// offset. Only its changes are read, so the offset cancels, and no estimate of the offset
    /// enters (a queue biases the estimate, and its corrections would read as queueing).
    /// kNoDelay: no frame completed.
    TimeNs delay_ns = kNoDelay;
    /// That frame's send stamp (robot clock): what the robot sent after it is still queued
    /// behind it, so the robot can tell the queue now, not as it was when that frame went.
    TimeNs frame_send_ns = 0;
    /// Data fragments of the frames that ended in the interval, and of them those lost
    /// (Reassembler::Counters: late ones are not): the loss the robot's recovery blocks
    /// must cover (net/fec_control.hpp).
    std::uint32_t fragments_ended = 0, fragments_missing = 0;
    static constexpr TimeNs kNoDelay = INT64_MIN;
    static constexpr TimeNs kMaxDelayMagnitude = TimeNs(1) << 62;  ///< beyond: refused (differences must not overflow)
};

using Message = std::variant<Hello, RobotDescription, Control, FrameFragment, HeadState, HeadCommand, ClockPing,
                             ClockPong, CommandEcho, FrameRecovery, ReceiverReport>;

enum class DecodeStatus {
    Ok,
    Truncated,       ///< shorter than its header or fields say
    BadMagic,        ///< not a panoview packet
    BadVersion,      ///< another protocol version
    UnknownType,
    LengthMismatch,  ///< header length disagrees with the bytes present
    Oversized,       ///< a size or count beyond panoview's limits
    BadValue,        ///< NaN/inf, an out-of-range angle, an inconsistent field
};
const char* decode_status_name(DecodeStatus s);

/// Encodes one message with its header into `out` (cleared first).
void encode(const Header& h, const Message& m, std::vector<std::uint8_t>& out);

/// Decodes exactly one message occupying all `n` bytes (a datagram, or one TCP message
/// once its length is known). On success `m` may point into `p` (FrameFragment::data).
DecodeStatus decode(const std::uint8_t* p, std::size_t n, Header& h, Message& m);

/// Reads only the header (for TCP framing); Ok when the header itself is valid.
DecodeStatus decode_header(const std::uint8_t* p, std::size_t n, Header& h);

// ---- The frame message carried (fragmented) by FrameFragments -----------------------

enum class ImageEncoding : std::uint8_t { Jpeg = 1, RawBgr = 2 };

/// On the wire the encoding byte's top bit says a range image follows the image
/// (docs/protocol.md): its size (u16 width, u16 height: the image's divided by 1, 2 or 4)
/// and its deflated bytes (net/depth_codec.hpp).
constexpr std::uint8_t kEncodingHasDepth = 0x80;

struct EncodedEye {
    FrameStamp stamp;
    ImageEncoding encoding = ImageEncoding::Jpeg;
    std::uint16_t width = 0, height = 0;
    std::vector<std::uint8_t> data;
    /// The range image, when the robot side sends one: 0 x 0 and empty otherwise.
    std::uint16_t depth_width = 0, depth_height = 0;
    std::vector<std::uint8_t> depth_data;
};

/// One eye frame, or two (one of each eye), each with its own stamp: capture times and
/// orientations may differ (unsynchronised cameras). panoview's robot sends one per message.
struct FrameMessage {
    TimeNs send_time_ns = 0;  ///< robot clock, just before fragmenting
    std::vector<EncodedEye> eyes;
};

void encode_frame(const FrameMessage& f, std::vector<std::uint8_t>& out);
DecodeStatus decode_frame(const std::uint8_t* p, std::size_t n, FrameMessage& f);

}  // namespace panoview::net
