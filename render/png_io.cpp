#include "render/png_io.h"

#include <png.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace nigori::render {

namespace {

[[noreturn]] void PngError(png_structp png, png_const_charp message) {
    // libpng requires this not to return; the message is kept for the exception.
    auto* text = static_cast<std::string*>(png_get_error_ptr(png));
    *text = message;
    png_longjmp(png, 1);
}

void PngWarning(png_structp, png_const_charp) {}

/// Writes img as a PNG into an open file; throws std::runtime_error naming path.
void WritePngTo(std::FILE* file, const Image& img, const std::string& path, int zlibLevel) {
    std::string message;
    png_structp png =
        png_create_write_struct(PNG_LIBPNG_VER_STRING, &message, PngError, PngWarning);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (png == nullptr || info == nullptr) {
        png_destroy_write_struct(&png, nullptr);
        throw std::runtime_error("cannot write " + path + ": out of memory");
    }
    // One RGB row buffer; filled per row so the RGBA image is never copied whole.
    std::vector<png_byte> row(3 * static_cast<std::size_t>(img.width));
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        // libpng's "Write Error" is a short write: errno says why (a full disk).
        const int err = errno;
        throw std::runtime_error("cannot write " + path + ": " + message +
                                 (err != 0 ? std::string(" (") + std::strerror(err) + ")" : ""));
    }
    png_init_io(png, file);
    png_set_compression_level(png, zlibLevel);
    // Frames are mostly flat colour, where the "up" filter alone compresses about as well as
    // libpng's adaptive choice at a fraction of its cost.
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_IHDR(png, info, static_cast<png_uint_32>(img.width),
                 static_cast<png_uint_32>(img.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    png_write_info(png, info);
    for (int y = 0; y < img.height; ++y) {
        const std::uint8_t* src = &img.rgba[4 * static_cast<std::size_t>(y) * img.width];
        for (int x = 0; x < img.width; ++x) {
            row[3 * x] = src[4 * x];
            row[3 * x + 1] = src[4 * x + 1];
            row[3 * x + 2] = src[4 * x + 2];
        }
        png_write_row(png, row.data());
    }
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
}

}  // namespace

std::string EncodePng(const Image& img, int zlibLevel) {
    char* data = nullptr;
    std::size_t size = 0;
    std::FILE* file = open_memstream(&data, &size);
    if (file == nullptr) throw std::runtime_error("cannot encode a PNG: out of memory");
    try {
        WritePngTo(file, img, "a PNG in memory", zlibLevel);
    } catch (...) {
        std::fclose(file);
        std::free(data);
        throw;
    }
    std::fclose(file);  // sets data and size
    std::string bytes(data, size);
    std::free(data);
    return bytes;
}

void WritePng(const Image& img, const std::string& path, int zlibLevel) {
    // Written under a temporary name and renamed: a frame that was there stays whole until its
    // new version is complete, and a failed write (a full disk) leaves no partial file.
    const std::string tmp = path + ".tmp";
    std::FILE* file = std::fopen(tmp.c_str(), "wb");
    if (file == nullptr) {
        throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    }
    try {
        errno = 0;
        WritePngTo(file, img, path, zlibLevel);
        if (std::fflush(file) != 0 || std::ferror(file)) {
            throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
        }
    } catch (...) {
        std::fclose(file);
        std::remove(tmp.c_str());
        throw;
    }
    if (std::fclose(file) != 0) {
        const int err = errno;
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot write " + path + ": " + std::strerror(err));
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        std::remove(tmp.c_str());
        throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " +
                                 std::strerror(err));
    }
}

Image ReadPng(const std::string& path) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) {
        throw std::runtime_error("cannot read " + path + ": " + image.message);
    }
    image.format = PNG_FORMAT_RGBA;
    Image out(static_cast<int>(image.width), static_cast<int>(image.height));
    if (!png_image_finish_read(&image, nullptr, out.rgba.data(), 0, nullptr)) {
        const std::string message = image.message;
        png_image_free(&image);
        throw std::runtime_error("cannot read " + path + ": " + message);
    }
    return out;
}

}  // namespace nigori::render
