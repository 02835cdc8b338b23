#pragma once
/// Where a run starts: a case's initial state, or a checkpoint's state with its settings
/// changed by overrides (as `--set`). The one place that builds a Simulation for run, resume,
/// branch, render and the shell, and that refuses overrides a checkpoint's state cannot take.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "case/case.h"
#include "case/case_loader.h"
#include "core/simulation.h"
#include "replay/checkpoint.h"

namespace nigori {

/// Overrides that change what describes the particle set (geometry, spacing, particle
/// count: particles.*, domain.*, [[fluid]], [[wall]], ...), which a checkpoint's state (or a
/// live simulation) cannot take. keys lists them; what() names them.
class StateKeysRefused : public std::runtime_error {
  public:
    explicit StateKeysRefused(std::vector<KeyChange> keys_);
    std::vector<KeyChange> keys;
};

/// A case with overrides applied and what they changed.
struct ChangedCase {
    Case c;
    std::vector<KeyChange> changes;  ///< against the base, in ResolvedToml order
};

/// base with overrides ("KEY=VALUE", checked as the case file is: CaseError) applied to its
/// resolved text; sourceName names the overrides in messages. The result keeps base's
/// sourcePath. Throws StateKeysRefused if an override describes the state.
ChangedCase ApplyOverrides(const Case& base, const std::vector<std::string>& overrides,
                           const std::string& sourceName);

/// "a, b and 3 more" of the changed keys, for messages.
std::string ListKeys(const std::vector<KeyChange>& changes);

/// The changes that describe the state.
std::vector<KeyChange> StateChanges(const std::vector<KeyChange>& changes);

/// A simulation ready to step, its settings and where it came from.
struct RunStart {
    Case c;
    std::unique_ptr<Simulation> sim;
    std::vector<KeyChange> changes;  ///< the overrides against the checkpoint's own settings
    /// From a checkpoint: the record of that checkpoint as the parent of a new run (a
    /// branch's [parent]); the checkpoint's own parent is `inherited`.
    std::optional<CheckpointParent> asParent;
    std::optional<CheckpointParent> inherited;
};

/// Refuses (std::runtime_error, "KEY: message") a case whose particles and neighbour grid
/// would not fit in the memory this process may use, estimated before anything is allocated,
/// naming the block, wall or domain key that drives it (issue 15 item 8: a giant box or
/// spacing = 1e-7 ended in a bare std::bad_alloc). The budget is the least of: this machine's
/// memory, the address-space and data limits (ulimit -v, -d) less what the process maps
/// already, the cgroup's memory.max less its use, and maxMemory (B, `--max-memory`; 0: no such
/// limit). StartFromCase and RestoreSimulation call it.
void CheckParticleBudget(const Case& c, double maxMemory = 0);

/// The memory a run may use (B) and what sets it ("this machine's memory", "the address-space
/// limit (ulimit -v)", ...), as CheckParticleBudget counts it.
struct MemoryBudget {
    double bytes = 0;
    std::string limit;
};
MemoryBudget AvailableMemory(double maxMemory = 0);

/// Parses a memory size, "4G", "512M", "1.5GB", "2000000" (B): k, M, G, T are powers of 1024
/// (an optional trailing "B" or "iB"). Returns a negative number if text is not one.
double ParseMemorySize(const std::string& text);

/// The case's initial state; maxMemory as CheckParticleBudget.
RunStart StartFromCase(const Case& c, double maxMemory = 0);

/// The checkpoint's case with overrides (as ApplyOverrides: CaseError, StateKeysRefused) and
/// a simulation restored to its state, so the next Step() continues bit for bit. where names
/// the checkpoint in the parent record and in messages (an absolute path, or what the shell
/// calls an in-memory state). Throws CheckpointError if the state does not fit its case.
RunStart StartFromCheckpoint(const Checkpoint& ck, const std::string& where,
                             const std::vector<std::string>& overrides = {}, double maxMemory = 0);

/// A simulation with settings c (which describe ck's particle set) restored to the state of
/// ck; where names ck in messages. Throws CheckpointError if the state does not fit, and
/// std::runtime_error ("WHERE: KEY: ...") for a case beyond CheckParticleBudget.
std::unique_ptr<Simulation> RestoreSimulation(const Case& c, const Checkpoint& ck,
                                              const std::string& where, double maxMemory = 0);

/// The record of checkpoint ck (named where) as the parent of a run with these changes.
CheckpointParent ParentRecord(const Checkpoint& ck, const std::string& where,
                              const std::vector<KeyChange>& changes);

}  // namespace nigori
