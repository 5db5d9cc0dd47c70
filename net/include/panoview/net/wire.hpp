#pragma once
// Bounds-checked big-endian (network order) byte writing and reading. A Reader never
// reads past its end: every read reports failure instead, so a truncated or lying packet
// cannot make a decoder touch memory it was not given.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace panoview::net {

class Writer {
public:
    explicit Writer(std::vector<std::uint8_t>& out) : out_(out) {}
    void u8(std::uint8_t v) { out_.push_back(v); }
    void u16(std::uint16_t v) { put(v, 2); }
    void u32(std::uint32_t v) { put(v, 4); }
    void u64(std::uint64_t v) { put(v, 8); }
    void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
    void f64(double v) {
        std::uint64_t u;
        std::memcpy(&u, &v, 8);
        u64(u);
    }
    void bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        out_.insert(out_.end(), b, b + n);
    }
    void str(const std::string& s) {
        u16(static_cast<std::uint16_t>(std::min<std::size_t>(s.size(), 0xffff)));
        bytes(s.data(), std::min<std::size_t>(s.size(), 0xffff));
    }
    std::size_t size() const { return out_.size(); }
    /// Overwrite a u32 written earlier (lengths known only at the end).
    void patch_u32(std::size_t at, std::uint32_t v) {
        for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<std::uint8_t>(v >> (24 - 8 * i));
    }

private:
    void put(std::uint64_t v, int n) {
        for (int i = n - 1; i >= 0; --i) out_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    std::vector<std::uint8_t>& out_;
};

class Reader {
public:
    Reader(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
    bool ok() const { return ok_; }
    std::size_t remaining() const { return ok_ ? n_ - pos_ : 0; }
    std::size_t position() const { return pos_; }
    std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
    std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
    std::uint32_t u32() { return static_cast<std::uint32_t>(get(4)); }
    std::uint64_t u64() { return get(8); }
    std::int64_t i64() { return static_cast<std::int64_t>(get(8)); }
    double f64() {
        const std::uint64_t u = get(8);
        double d;
        std::memcpy(&d, &u, 8);
        return d;
    }
    /// A view of the next n bytes (nullptr and failure if fewer remain).
    const std::uint8_t* view(std::size_t n) {
        if (!ok_ || n > n_ - pos_) {
            ok_ = false;
            return nullptr;
        }
        const std::uint8_t* v = p_ + pos_;
        pos_ += n;
        return v;
    }
    std::string str(std::size_t max_len) {
        const std::size_t n = u16();
        if (n > max_len) ok_ = false;
        const std::uint8_t* v = view(n);
        return v ? std::string(reinterpret_cast<const char*>(v), n) : std::string();
    }

private:
    std::uint64_t get(int n) {
        if (!ok_ || std::size_t(n) > n_ - pos_) {
            ok_ = false;
            return 0;
        }
        std::uint64_t v = 0;
        for (int i = 0; i < n; ++i) v = (v << 8) | p_[pos_ + i];
        pos_ += n;
        return v;
    }
    const std::uint8_t* p_;
    std::size_t n_;
    std::size_t pos_ = 0;
    bool ok_ = true;
};

}  // namespace panoview::net
