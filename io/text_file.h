#pragma once
/// Whole text files written atomically: under a temporary name (PATH.tmp), then renamed over
/// PATH, so a full disk or a kill leaves the old file as it was (issue 15 items 3 and 7).
#include <filesystem>
#include <string>

namespace nigori {

/// Writes text as the whole file at path. Throws std::runtime_error naming the file (the
/// temporary is removed, the old file stays) if it cannot.
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

}  // namespace nigori
