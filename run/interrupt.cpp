#include "run/interrupt.h"

#include <atomic>
#include <csignal>

namespace nigori {

namespace {

// A signal handler can only reach process-wide state: these two atomics are the only
// globals of the run layer.
std::atomic<bool> interruptRequested{false};
std::atomic<int> interruptSignal{0};
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void OnInterrupt(int sig) {
    interruptRequested = true;
    interruptSignal = sig;
    std::signal(sig, SIG_DFL);  // a second Ctrl-C (or kill) ends the process at once
}

}  // namespace

InterruptGuard::InterruptGuard() {
    interruptRequested = false;
    interruptSignal = 0;
    previousInt = std::signal(SIGINT, OnInterrupt);
    previousTerm = std::signal(SIGTERM, OnInterrupt);
}

InterruptGuard::~InterruptGuard() {
    std::signal(SIGINT, previousInt);
    std::signal(SIGTERM, previousTerm);
}

bool InterruptGuard::Requested() { return interruptRequested; }

const char* InterruptGuard::SignalName() {
    switch (interruptSignal.load()) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        default:
            return "a signal";
    }
}

}  // namespace nigori
