#include "io/text_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace nigori {

namespace fs = std::filesystem;

void WriteFileAtomically(const fs::path& path, const std::string& text) {
    const fs::path tmp = path.string() + ".tmp";
    errno = 0;
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (out) out.close();
        if (!out) {
            const int err = errno;
            std::error_code ec;
            fs::remove(tmp, ec);
            throw std::runtime_error(fmt::format("cannot write '{}': {}", path.string(),
                                                 err != 0 ? std::strerror(err) : "I/O error"));
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        const std::string why = ec.message();
        fs::remove(tmp, ec);
        throw std::runtime_error(
            fmt::format("cannot rename '{}' to '{}': {}", tmp.string(), path.string(), why));
    }
}

}  // namespace nigori
