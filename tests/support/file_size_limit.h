#pragma once
/// A file-size limit (RLIMIT_FSIZE) for the scope of a test, with SIGXFSZ ignored, so that a
/// write beyond it fails with EFBIG as on a full disk; the limit and the signal's handler are
/// restored when the guard goes.
#include <sys/resource.h>

#include <csignal>

namespace nigori::testing {

class FileSizeLimit {
  public:
    /// Writes past `bytes` (of any one file) fail while the guard lives.
    explicit FileSizeLimit(rlim_t bytes) {
        struct sigaction ignore {};
        ignore.sa_handler = SIG_IGN;
        sigaction(SIGXFSZ, &ignore, &previousHandler);
        getrlimit(RLIMIT_FSIZE, &previousLimit);
        rlimit small = previousLimit;
        small.rlim_cur = bytes;
        set = setrlimit(RLIMIT_FSIZE, &small) == 0;
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &previousLimit);
        sigaction(SIGXFSZ, &previousHandler, nullptr);
    }
    FileSizeLimit(const FileSizeLimit&) = delete;
    FileSizeLimit& operator=(const FileSizeLimit&) = delete;
    /// Whether the limit took effect.
    bool Set() const { return set; }

  private:
    struct sigaction previousHandler {};
    rlimit previousLimit{};
    bool set = false;
};

}  // namespace nigori::testing
