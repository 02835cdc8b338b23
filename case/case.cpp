/// Definitions of case/case.h.
#include "case/case.h"

#include <fmt/format.h>

#include <charconv>
#include <string_view>

namespace nigori {

bool ParseFrameSize(const std::string& text, int& width, int& height) {
    const auto parse = [](std::string_view s, int& out) {
        if (s.empty() || s.front() < '0' || s.front() > '9') return false;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
        return r.ec == std::errc() && r.ptr == s.data() + s.size() && out >= MinFrameSize &&
               out <= MaxFrameSize;
    };
    const auto x = text.find('x');
    if (x == std::string::npos) return false;
    int w = 0, h = 0;
    if (!parse(std::string_view(text).substr(0, x), w) ||
        !parse(std::string_view(text).substr(x + 1), h))
        return false;
    if (static_cast<long long>(w) * h > MaxFramePixels) return false;
    width = w;
    height = h;
    return true;
}

std::string FrameSizeLimits() {
    return fmt::format(
        "each {}..{} and at most {} pixels in all (the largest: {}x{}, {}x{} or 11585x11585)",
        MinFrameSize, MaxFrameSize, MaxFramePixels, MaxFrameSize, MaxFramePixels / MaxFrameSize,
        MaxFramePixels / MaxFrameSize, MaxFrameSize);
}

}  // namespace nigori
