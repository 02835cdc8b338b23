#include "run/run_log.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace nigori {

namespace {

/// Forwards to a console sink after erasing the progress bar.
class BarAwareSink : public spdlog::sinks::sink {
  public:
    BarAwareSink(std::shared_ptr<spdlog::sinks::sink> inner_, std::shared_ptr<ConsoleLine> line_)
        : inner(std::move(inner_)), line(std::move(line_)) {}
    void log(const spdlog::details::log_msg& msg) override {
        std::lock_guard lock(line->mutex);
        line->EraseLocked();
        inner->log(msg);
        inner->flush();
    }
    void flush() override { inner->flush(); }
    void set_pattern(const std::string& pattern) override { inner->set_pattern(pattern); }
    void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
        inner->set_formatter(std::move(formatter));
    }

  private:
    std::shared_ptr<spdlog::sinks::sink> inner;
    std::shared_ptr<ConsoleLine> line;
};

}  // namespace

std::shared_ptr<spdlog::logger> OpenRunLog(const std::string& path, bool append, bool quiet,
                                           std::shared_ptr<ConsoleLine> line) {
    auto fileSink = std::make_shared<spdlog::sinks::basic_file_sink_mt>(path, !append);
    fileSink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
    fileSink->set_level(spdlog::level::debug);
    auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    auto consoleSink = std::make_shared<BarAwareSink>(console, std::move(line));
    consoleSink->set_pattern("%^%l%$: %v");
    consoleSink->set_level(quiet ? spdlog::level::warn : spdlog::level::info);
    auto logger =
        std::make_shared<spdlog::logger>("nigori", spdlog::sinks_init_list{fileSink, consoleSink});
    logger->set_level(spdlog::level::debug);
    logger->flush_on(spdlog::level::warn);
    return logger;
}

DefaultLoggerGuard::DefaultLoggerGuard(std::shared_ptr<spdlog::logger> logger)
    : previous(spdlog::default_logger()), current(std::move(logger)) {
    spdlog::set_default_logger(current);
}

DefaultLoggerGuard::~DefaultLoggerGuard() {
    current->flush();
    spdlog::set_default_logger(previous);
}

}  // namespace nigori
