#pragma once
/// SIGINT and SIGTERM during a run: the driver stops after the current step and the run
/// writes a checkpoint. A second signal ends the process at once.
namespace nigori {

/// Installs the handlers while alive (and clears an earlier request), then restores the
/// previous ones.
class InterruptGuard {
  public:
    InterruptGuard();
    ~InterruptGuard();
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;

    /// Whether a signal arrived since the guard was made.
    static bool Requested();
    /// "SIGINT", "SIGTERM" or "a signal".
    static const char* SignalName();

  private:
    void (*previousInt)(int) = nullptr;
    void (*previousTerm)(int) = nullptr;
};

}  // namespace nigori
