#pragma once
/// The log of a run: OUT/run.log (everything, debug included) and the console (info, or
/// warnings only with --quiet), the console sink erasing the progress bar first.
#include <memory>
#include <string>

#include "run/progress.h"

namespace spdlog {
class logger;
}

namespace nigori {

/// Opens the run's logger; append continues an existing run.log. Throws on an I/O error.
std::shared_ptr<spdlog::logger> OpenRunLog(const std::string& path, bool append, bool quiet,
                                           std::shared_ptr<ConsoleLine> line);

/// Makes a logger the default one while alive, then restores the previous default.
class DefaultLoggerGuard {
  public:
    explicit DefaultLoggerGuard(std::shared_ptr<spdlog::logger> logger);
    ~DefaultLoggerGuard();
    DefaultLoggerGuard(const DefaultLoggerGuard&) = delete;
    DefaultLoggerGuard& operator=(const DefaultLoggerGuard&) = delete;

  private:
    std::shared_ptr<spdlog::logger> previous, current;
};

}  // namespace nigori
