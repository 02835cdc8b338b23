#pragma once
/// The checkpoints of a run directory: OUT/checkpoints/checkpoint_<step, 10 digits>.ckpt, so
/// that file names sort in step (= time) order.
#include <cstdint>
#include <string>
#include <vector>

namespace nigori {

struct CheckpointFile {
    std::int64_t step = 0;
    std::string path;  ///< dir/name
};

/// "checkpoint_0000001234.ckpt".
std::string CheckpointFileName(std::int64_t step);

/// The checkpoint files in dir, oldest (lowest step) first; none if dir does not exist.
/// Other files (temporaries, *.damaged) are ignored.
std::vector<CheckpointFile> ListCheckpoints(const std::string& dir);

/// Removes every checkpoint file and leftover temporary in dir; returns how many.
int RemoveCheckpoints(const std::string& dir);

/// Removes the oldest checkpoint files until at most keep remain (keep 0: keep all); returns
/// how many were removed.
int PruneCheckpoints(const std::string& dir, int keep);

/// The directory of a run that holds this checkpoint (OUT for OUT/checkpoints/x.ckpt), or ""
/// if the file is not in a checkpoints/ folder.
std::string RunDirectoryOf(const std::string& checkpointPath);

}  // namespace nigori
