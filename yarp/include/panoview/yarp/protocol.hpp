#pragma once
// YARP's wire protocol, spoken natively (YARP is not in Debian): bottles, the tcp and
// fast_tcp carriers' framing, envelopes, images, the name server's text commands and the
// control board's streaming commands. Pure encode/decode, no sockets (client.hpp has
// those). Stand-alone: it depends on nothing else of panoview, so other tools can use it.
// Facts from YARP's source and real YARP 4.0 captures (../shared/yarp-notes.md,
// ../shared/yarp-captures/); docs/icub.md says what was tested.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace panoview::yarp {

/// Errors read "where: what", like the rest of panoview.
struct Error : std::runtime_error {
    Error(const std::string& where, const std::string& what) : std::runtime_error(where + ": " + what) {}
};

// ---- Bottles -------------------------------------------------------------------------

/// YARP 4.0 renumbered the float tags: FLOAT64 is 20 (3.x: 10), FLOAT32 is 10 (3.x: 128).
enum class WireVersion { Yarp3, Yarp4 };
const char* wire_version_name(WireVersion v);

namespace tag {
constexpr std::int32_t kInt8 = 32, kInt16 = 64, kInt32 = 1, kInt64 = 17, kVocab32 = 9, kVocab64 = 18, kString = 4,
                       kBlob = 12, kList = 256, kDict = 512;
constexpr std::int32_t float64(WireVersion v) { return v == WireVersion::Yarp4 ? 20 : 10; }
constexpr std::int32_t float32(WireVersion v) { return v == WireVersion::Yarp4 ? 10 : 128; }
}  // namespace tag

/// A four-character code packed little-endian ("ok" -> 6F 6B 00 00).
constexpr std::uint32_t vocab(const char* s) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4 && s[i]; ++i) v |= std::uint32_t(std::uint8_t(s[i])) << (8 * i);
    return v;
}
std::string vocab_text(std::uint32_t v);

struct Value;
using List = std::vector<Value>;
struct Vocab {
    std::uint32_t code = 0;
    bool operator==(const Vocab&) const = default;
};
struct Blob {
    std::vector<std::uint8_t> bytes;
    bool operator==(const Blob&) const = default;
};
struct Float32 {
    float v = 0;
    bool operator==(const Float32&) const = default;
};
struct Value {
    std::variant<std::int32_t, std::int64_t, double, Float32, Vocab, std::string, Blob, List> v;
    bool operator==(const Value&) const = default;
    bool is_list() const { return std::holds_alternative<List>(v); }
    const List& list() const { return std::get<List>(v); }
    /// A number of any numeric type as a double; nullopt for others.
    std::optional<double> number() const;
};

/// A bottle as YARP writes it: a list, specialised (one tag for all elements, none per
/// element) when every element has the same primitive type.
std::vector<std::uint8_t> encode_bottle(const List& items, WireVersion v);
/// Decodes one bottle occupying exactly `n` bytes. Throws yarp::Error naming the fault.
List decode_bottle(const std::uint8_t* p, std::size_t n, WireVersion v);
/// The same, reporting how many bytes it used (for a bottle followed by other data).
List decode_bottle_prefix(const std::uint8_t* p, std::size_t n, WireVersion v, std::size_t& used);

// ---- Carriers and messages --------------------------------------------------------

enum class Carrier { Tcp, FastTcp };
/// The 8-byte connection header ('Y' 'A' int32 7777+spec 'R' 'P'): tcp (with acks) is
/// spec 131, fast_tcp (none) 3. Then the sender's name (int32 length with NUL, name, NUL).
std::vector<std::uint8_t> encode_connection_header(Carrier c, const std::string& sender);
/// Parses a connection header's first 8 bytes; nullopt if they are not one.
std::optional<Carrier> parse_carrier(const std::uint8_t* p8);
/// 'Y' 'A' int32 'R' 'P': the receiver's reply (its port number) and, with value 0, the ack.
std::vector<std::uint8_t> encode_yarp_int(std::int32_t value);
std::optional<std::int32_t> parse_yarp_int(const std::uint8_t* p8);

/// The port command starting every message: '~' and a key ('D' data, 'd' data wanting a
/// reply, 'r' reverse), or key 0 with text ("D <seq> <time>": data with an envelope).
struct PortCommand {
    char key = 'D';
    std::string text;  ///< with key 0
};
struct Envelope {
    std::int64_t seq = 0;
    double time_s = 0;            ///< the sender's clock
    std::int64_t time_ns = 0;     ///< the same, exact from the digits
};

/// One message on a tcp or fast_tcp connection: 'Y' 'A' 10 'R' 'P', the 10-byte index,
/// the blocks' lengths, a zero reply length, then the blocks. Block 0 is the port command.
std::vector<std::uint8_t> encode_message(const PortCommand& cmd, const std::vector<std::vector<std::uint8_t>>& payload_blocks);
/// A data message with an envelope ("D <seq> <time %.15g>").
std::vector<std::uint8_t> encode_data_message(const std::vector<std::uint8_t>& payload, const Envelope* env);

struct Message {
    PortCommand command;
    std::optional<Envelope> envelope;
    std::vector<std::uint8_t> payload;  ///< every block after the port command, concatenated
};

/// Incremental reader of messages from a byte stream (after the connection header).
/// feed() takes whatever arrived; next() returns complete messages. Acks and other
/// 'Y' 'A' n 'R' 'P' words with n != 10 are counted and skipped. Throws yarp::Error on
/// bytes that cannot be YARP (the connection should then be dropped).
class MessageReader {
public:
    explicit MessageReader(std::size_t max_message_bytes = 64u << 20) : max_(max_message_bytes) {}
    void feed(const std::uint8_t* p, std::size_t n);
    std::optional<Message> next();
    std::uint64_t acks() const { return acks_; }

private:
    std::vector<std::uint8_t> buf_;
    std::size_t pos_ = 0;
    std::size_t max_;
    std::uint64_t acks_ = 0;
};

/// Parses "D <seq> <time>" (or "<seq> <time>"); nullopt if it is not an envelope.
std::optional<Envelope> parse_envelope(const std::string& text);

// ---- Images -------------------------------------------------------------------------

/// A yarp::sig::Image as sent: a 60-byte header (a bottle (mat CODE (depth size quantum w
/// h) blob)) and the pixels, rows padded to `quantum`. YARP 3.5 to 3.12 send the quantum
/// as a 16-bit field with a 16-bit "top is low" flag above it (1 << 16 | 8 for a quantum
/// of 8); YARP 4.0 sends a plain 32-bit quantum.
struct YarpImage {
    std::uint32_t pixel_code = vocab("rgb");
    int width = 0, height = 0, depth = 3, quantum = 8;
    std::vector<std::uint8_t> pixels;  ///< tight rows (no padding), top row first
};
constexpr std::uint32_t kPixelRgb = vocab("rgb"), kPixelBgr = vocab("bgr"), kPixelMono = vocab("mono"),
                        kPixelRgba = vocab("rgba");
/// Throws yarp::Error for a header that is not an image or sizes that do not add up.
YarpImage decode_image(const std::vector<std::uint8_t>& payload, std::size_t max_side = 8192,
                       WireVersion v = WireVersion::Yarp4);
/// As YARP of that version writes it (3.x: the flag set above the quantum).
std::vector<std::uint8_t> encode_image(const YarpImage& img, WireVersion v = WireVersion::Yarp4);

// ---- Name server (plain text) -------------------------------------------------------

struct Contact {
    std::string name, host, carrier = "tcp";
    int port = 0;
};
std::string ns_query_text(const std::string& port);
std::string ns_register_text(const std::string& port, const std::string& host, int tcp_port);
std::string ns_unregister_text(const std::string& port);
/// Parses a reply (lines up to "*** end of message"): the registration, or nullopt when
/// the name is not registered. Throws yarp::Error for a reply that is not the name server's.
std::optional<Contact> parse_ns_reply(const std::string& reply);
/// yarp.conf ("host port [yarp|ros]"): $YARP_CONFIG_HOME, $XDG_CONFIG_HOME/yarp, ~/.config/yarp.
std::optional<Contact> read_yarp_conf();

// ---- Control board ------------------------------------------------------------------

/// A streaming command to .../command:i: the bottle (head vocabs) (values). The head is
/// [ipod] [dpos] / [ipos] [poss] in YARP 4.0, and the method alone, [dpos] / [poss], in 3.x.
std::vector<std::uint8_t> encode_position_direct(const std::vector<double>& joints_deg, WireVersion v);
std::vector<std::uint8_t> encode_position_move(const std::vector<double>& joints_deg, WireVersion v);
/// RPC: one control mode per joint (e.g. vocab("posd")) for all joints. YARP 4.0: the
/// thrift call setControlModeAllRPC(list) on /ROBOT/head/nws/rpc:i; YARP 3.x: the vocab
/// command [set] [icmd] [cmds] (modes...) on /ROBOT/head/rpc:i. Both answer [ok] on success.
std::vector<std::uint8_t> encode_set_control_modes(const std::vector<std::uint32_t>& modes, WireVersion v);
std::vector<std::uint8_t> encode_set_control_mode_all(std::uint32_t mode, int joints, WireVersion v);
/// True when an RPC reply is [ok] (4.0's ReturnValue and 3.x's answer alike).
bool reply_is_ok(const List& reply);
/// The joints' control modes (vocabs) in a stateExt:o message (the JointStateData struct,
/// its controlMode field); nullopt when the message marks them invalid. Throws when the
/// payload is not that struct.
std::optional<std::vector<std::uint32_t>> decode_state_ext_control_modes(const std::vector<std::uint8_t>& payload,
                                                                         WireVersion v);
/// A state:o payload: the joint values (a list of doubles). Throws when it is not one.
std::vector<double> decode_joint_vector(const std::vector<std::uint8_t>& payload, WireVersion v);

}  // namespace panoview::yarp
