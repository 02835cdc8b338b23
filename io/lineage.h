#pragma once
/// OUT/lineage.toml: where a run came from. `nigori run` writes one without a parent, `nigori
/// branch` one whose [parent] names the checkpoint (path, state hash, file checksum, time,
/// step) and the settings the branch changed; `nigori resume` appends a [[resume]] entry.
/// `nigori lineage OUT...` draws the family tree from these files (run/lineage_tree.h).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "replay/checkpoint.h"

namespace nigori {

/// One `nigori resume` of a run.
struct ResumeRecord {
    std::string checkpoint;  ///< file name in OUT/checkpoints
    double time = 0;         ///< s
    std::int64_t step = 0;
    std::string at;  ///< UTC, ISO 8601
};

struct Lineage {
    std::string run;       ///< the run directory as given when it was made
    std::string caseName;  ///< name of the case
    std::string created;   ///< UTC, ISO 8601
    /// The run directory of the parent checkpoint, absolute ("" for a root run).
    std::string parentRun;
    std::optional<CheckpointParent> parent;  ///< absent for a run started with `nigori run`
    std::vector<ResumeRecord> resumes;
    /// s, the stop time the run was started (or last resumed) with by --until; absent: the
    /// case's time.end. `nigori resume` without --until continues to it.
    std::optional<double> until;
};

/// "OUT/lineage.toml".
std::string LineagePath(const std::string& runDir);

/// Writes OUT/lineage.toml atomically. Throws std::runtime_error on an I/O error.
void WriteLineage(const std::string& runDir, const Lineage& lineage);

/// Reads OUT/lineage.toml; nullopt if it does not exist. Throws std::runtime_error if it
/// cannot be parsed.
std::optional<Lineage> ReadLineage(const std::string& runDir);

/// The current time, UTC, ISO 8601 ("2026-12-13T11:45:02Z").
std::string UtcNow();

}  // namespace nigori
