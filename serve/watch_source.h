#pragma once
/// `nigori serve RUN_DIR --watch`: follows a `nigori run` that another process is writing,
/// read-only. A thread looks at the directory twice a second: the rows diagnostics.csv has
/// gained (complete lines only) and the newest field file, loaded as the moment frames are
/// drawn from. Nothing is written to the directory.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "serve/source.h"

namespace nigori::serve {

class WatchSource final : public Source {
  public:
    /// Throws std::runtime_error if runDir is not the run directory of nigori run (no
    /// case.resolved.toml).
    explicit WatchSource(std::string runDir);
    ~WatchSource() override;
    WatchSource(const WatchSource&) = delete;
    WatchSource& operator=(const WatchSource&) = delete;

    bool ReadOnly() const override { return true; }
    std::string State(std::uint64_t& version) override;
    std::uint64_t WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) override;
    std::string Rows(const std::string& branch, std::size_t from) override;
    std::shared_ptr<const Moment> Latest(std::chrono::milliseconds wait) override;
    std::string Keys() override { return "[]"; }
    std::uint64_t Submit(const std::string& line) override;
    CommandOutcome Wait(std::uint64_t id, std::chrono::milliseconds timeout) override;
    void Pause() override;
    /// The movie of RUN_DIR/frames (the frames nigori run draws at output.frame_every),
    /// encoded into a temporary file: nothing is written to the run directory.
    std::string Movie(const std::string& branch, double fps) override;
    void Shutdown() override;

  private:
    void Work();
    bool Poll();  ///< true if anything changed

    std::string dir, name;
    double spacing = 0, smoothingRatio = 1.2, rhoS = 2650, frontReferenceX = 0, end = 0;
    Vec2 gravity{0, -9.81};
    std::mutex m;
    std::condition_variable changed, wake;
    bool stop = false;
    std::uint64_t version = 1;
    std::string header;
    std::vector<std::string> lines;
    std::size_t readOffset = 0;  ///< bytes of diagnostics.csv read
    unsigned long inode = 0;     ///< of the diagnostics.csv read (a resume renames a new one in)
    std::string snapshotPath;
    std::shared_ptr<const Moment> moment;
    std::string state;
    std::atomic<std::uint64_t> movies{0};  ///< movies made (each its own temporary file)
    std::thread worker;
};

}  // namespace nigori::serve
