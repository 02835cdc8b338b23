#pragma once
/// `nigori lineage OUT...`: the family tree of run directories, from their lineage.toml
/// (io/lineage.h) and their checkpoints.
#include <string>
#include <vector>

namespace nigori {

/// The family tree of the runs in dirs (and of their ancestors found on disk through the
/// [parent] records), one run per line, children below their parent with the branch point
/// and the changed settings. Throws std::runtime_error for a directory without lineage.toml.
std::string LineageTree(const std::vector<std::string>& dirs);

}  // namespace nigori
