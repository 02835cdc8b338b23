#pragma once
/// PNG files of an Image through libpng.
#include <string>

#include "render/image.h"

namespace nigori::render {

/// zlib level 1 with the "up" filter: ~5x faster than libpng's default (level 6, adaptive
/// filters) on frames, files ~1.5x larger (tools/bench --render measures it).
constexpr int DefaultPngLevel = 1;

/// Write img as an 8-bit RGB PNG (alpha dropped: frames are opaque) at zlib level 0..9.
/// Throws std::runtime_error naming the file if it cannot be written.
void WritePng(const Image& img, const std::string& path, int zlibLevel = DefaultPngLevel);

/// img as the bytes of an 8-bit RGB PNG file (for a server), as WritePng writes it. Throws
/// std::runtime_error if there is not the memory.
std::string EncodePng(const Image& img, int zlibLevel = DefaultPngLevel);

/// Read any PNG as 8-bit RGBA. Throws std::runtime_error if it cannot be read.
Image ReadPng(const std::string& path);

}  // namespace nigori::render
