#pragma once
/// `nigori inspect CKPT [--json]`: what a checkpoint holds, also for a damaged one (whatever
/// its header still says, and why it cannot be used).
#include <string>

#include "replay/checkpoint.h"

namespace nigori {

/// The report of the checkpoint at path, as text or as one JSON object with (at least)
/// format_version, time, step, n_particles, state_hash, checksum_ok and parent; also file,
/// valid, problem, writer, real_bytes, endianness, file_bytes, checksum, case, particles (by
/// type), counters, fields and settings (the resolved case text). Unknown values are null.
std::string InspectReport(const std::string& path, const CheckpointSummary& s, bool json);

}  // namespace nigori
