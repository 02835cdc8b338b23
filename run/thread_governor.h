#pragma once
/// Threads that yield to a busy machine (issue 19 target 5): OpenMP's barriers wait for the
/// slowest thread, so on a machine whose cores are taken by other processes a run with a thread
/// per core waits on descheduled threads at every parallel loop and runs slower than one thread.
/// Between steps the governor counts the runnable tasks of other processes and uses at most the
/// cores they leave free (never fewer than one, never more than asked for). The results do not
/// depend on the thread count (every reduction is serial or ordered), so the state stays the same
/// bit for bit whatever the machine's load.
#include <chrono>

namespace nigori {

/// Runnable tasks of the machine (procs_running of /proc/stat) less this process's own
/// running threads; -1 where /proc cannot be read.
int OtherRunnableTasks();

/// omp_set_num_threads between steps from the machine's load.
class ThreadGovernor {
  public:
    /// maxThreads: the count asked for (--threads, OMP_NUM_THREADS or one per core); cores:
    /// the processors this process may use.
    ThreadGovernor(int maxThreads, int cores);
    /// Before a step: at most every `period`, count the others' runnable tasks and set the
    /// thread count to min(maxThreads, max(1, cores - others)): lower at once, higher once two
    /// checks in a row allow it.
    void BeforeStep();
    /// Gives the count asked for back to OpenMP (at the end of a drive).
    ~ThreadGovernor();
    /// The count for `others` runnable tasks of other processes.
    int CountFor(int others) const;

  private:
    int maxThreads, cores, current;
    int previous;  ///< the count the last check allowed
    std::chrono::steady_clock::time_point next{};
    static constexpr std::chrono::milliseconds period{250};
};

/// A CPU-bound child process for as long as this object lives (the competitor of
/// `nigori_bench --contended` and of the governor's tests).
class BusyProcess {
  public:
    BusyProcess();
    ~BusyProcess();
    BusyProcess(const BusyProcess&) = delete;
    BusyProcess& operator=(const BusyProcess&) = delete;
    int Pid() const { return pid; }  ///< < 0 if fork failed

  private:
    int pid;
};

}  // namespace nigori
