// The thread governor (run/thread_governor.h): the count it picks for a load, the load it reads
// from /proc with a busy competitor, and that a governed run keeps the state of a fixed one.
#include "run/thread_governor.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <chrono>
#include <thread>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

TEST(ThreadGovernor, UsesTheCoresOthersLeaveFreeAndNoMoreThanAsked) {
    const ThreadGovernor two(2, 2);
    EXPECT_EQ(two.CountFor(0), 2);
    EXPECT_EQ(two.CountFor(1), 1);
    EXPECT_EQ(two.CountFor(7), 1);   // never fewer than one
    EXPECT_EQ(two.CountFor(-1), 2);  // no /proc: as asked
    const ThreadGovernor four(4, 16);
    EXPECT_EQ(four.CountFor(0), 4);  // never more than asked
    EXPECT_EQ(four.CountFor(13), 3);
}

TEST(ThreadGovernor, SeesABusyCompetitor) {
    ASSERT_GE(OtherRunnableTasks(), 0) << "/proc/stat or /proc/self/task unreadable";
    int least = 1 << 30;
    {
        const BusyProcess rival;
        ASSERT_GT(rival.Pid(), 0);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        // The competitor is always runnable: every reading counts it (and maybe others).
        for (int k = 0; k < 5; ++k) {
            least = std::min(least, OtherRunnableTasks());
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    EXPECT_GE(least, 1);
}

/// Changing the thread count between steps changes nothing: the state after 30 governed steps
/// (thread count forced to alternate) equals that of 30 steps on one thread.
TEST(ThreadGovernor, ChangingTheCountBetweenStepsKeepsTheState) {
    const SimulationSettings s = testing::DamBreak(10);
    const int asked = omp_get_max_threads();
    Simulation fixed(s), varied(s);
    omp_set_num_threads(1);
    for (int k = 0; k < 30; ++k) fixed.Step();
    for (int k = 0; k < 30; ++k) {
        omp_set_num_threads(1 + k % 2);
        varied.Step();
    }
    omp_set_num_threads(asked);
    EXPECT_EQ(fixed.StateHash(), varied.StateHash());
}

}  // namespace
}  // namespace nigori
