#pragma once

// Reads typed values from a fuzz input, front to back; past the end every value is its default. Numbers
// come from a selector byte: most selectors map onto [lo, hi], the rest give the hostile values (NaN,
// +-infinity, 0, -1, +-1e308, 1e-300) or the next 8 bytes as a raw double.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace ompl_mav::fuzz
{

class ByteReader
{
public:
    ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

    std::uint8_t byte(std::uint8_t otherwise = 0) { return pos_ < size_ ? data_[pos_++] : otherwise; }
    bool flag(bool otherwise = false) { return pos_ < size_ ? (byte() & 1) != 0 : otherwise; }
    /** An integer in [lo, hi] (hi - lo < 65536). */
    unsigned integer(unsigned lo, unsigned hi, unsigned otherwise)
    {
        if (pos_ >= size_)
            return otherwise;
        const unsigned v = byte() | (unsigned{byte()} << 8);
        return lo + v % (hi - lo + 1);
    }
    /** A number: usually in [lo, hi], sometimes hostile (see the file comment); `otherwise` past the end. */
    double number(double lo, double hi, double otherwise)
    {
        if (pos_ >= size_)
            return otherwise;
        const std::uint8_t selector = byte();
        constexpr double inf = std::numeric_limits<double>::infinity();
        switch (selector)
        {
        case 240:
            return std::numeric_limits<double>::quiet_NaN();
        case 241:
            return inf;
        case 242:
            return -inf;
        case 243:
            return 0.0;
        case 244:
            return -1.0;
        case 245:
            return 1e308;
        case 246:
            return -1e308;
        case 247:
            return 1e-300;
        case 248:
            return otherwise;
        case 249:
        {
            double raw = otherwise;
            if (size_ - pos_ >= sizeof raw)
            {
                std::memcpy(&raw, data_ + pos_, sizeof raw);
                pos_ += sizeof raw;
            }
            return raw;
        }
        default:
            break;
        }
        if (selector > 249)
            return otherwise;
        const double u = (selector * 256.0 + byte()) / (240.0 * 256.0);
        return lo + (hi - lo) * u;
    }
    /** A parameter value as text: a number (number()) or, for some selectors, a word. */
    std::string text(double lo, double hi)
    {
        static const char* const kWords[] = {"", "abc", "1x", "true", "maybe", "-0", "1e999", "0x10", " 1"};
        const std::uint8_t selector = byte();
        if (selector < sizeof(kWords) / sizeof(kWords[0]))
            return kWords[selector];
        const double v = number(lo, hi, 0.5 * (lo + hi));
        return std::isnan(v) ? "nan" : std::isinf(v) ? (v > 0 ? "inf" : "-inf") : std::to_string(v);
    }
    bool empty() const { return pos_ >= size_; }

private:
    const std::uint8_t* data_;
    std::size_t size_;
    std::size_t pos_{0};
};

} // namespace ompl_mav::fuzz
