#pragma once
/// What `nigori render SRC` renders: SRC resolved into a time-ordered list of snapshots and
/// the case's particle spacing. All kinds of SRC are told apart here; a checkpoint
/// is loaded at one place (LoadCheckpoint in render_source.cpp, through StartFromCheckpoint).
#include <cstdint>
#include <string>
#include <vector>

#include "core/particles.h"

namespace nigori {

enum class SnapshotKind {
    FieldFile,  ///< fields_<step>.h5 (field_writer.h)
    Checkpoint  ///< a checkpoint (replay/): the state of its case, restored (run/start.h)
};

/// The periodic axes of the run's case (`[domain] periodic_x`, `periodic_y`): the images a
/// loaded snapshot gets, so that splats and interpolation near a periodic side see the other.
struct PeriodicImages {
    bool x = false, y = false;
    Vec2 lower{0, 0}, upper{0, 0};  ///< m, the domain
    double margin = 0;              ///< m, images of the particles this close to a side
    bool Any() const { return x || y; }
};

struct SnapshotRef {
    SnapshotKind kind = SnapshotKind::FieldFile;
    std::string path;
    double time = 0;  ///< s
    std::int64_t step = 0;
    PeriodicImages images{};  ///< from the run's case
};

/// Appends to p a copy of every fluid particle within images.margin of a periodic side,
/// shifted by the period to the other side (and across a corner where both axes are periodic).
void AddPeriodicImages(const PeriodicImages& images, ParticleArrays& p);

struct RenderSource {
    std::string description;             ///< for messages, e.g. "run directory runs/dam"
    std::vector<SnapshotRef> snapshots;  ///< in time order, at least one
    double spacing = 0;                  ///< m, particles.spacing of the run's case; 0: unknown
    double smoothingRatio = 0;           ///< h / d0 of the run's case; 0: unknown
    PeriodicImages images{};             ///< the case's periodic axes (every snapshot's)
};

/// Resolve SRC: a run directory (OUT of `nigori run`: its fields/fields_*.h5, and the spacing
/// from case.resolved.toml), a fields directory or its fields.xmf, one field file (.h5; the
/// case is looked for in its parent run directory), or a checkpoint (.ckpt, .nigori, or a
/// checkpoints directory, or a run directory that has only checkpoints). Throws
/// std::runtime_error saying what SRC is and what is missing.
RenderSource OpenRenderSource(const std::string& src);

/// The particles of a snapshot, with their periodic images (AddPeriodicImages); only: the
/// registry fields needed (position and type are always read), empty for all. Throws
/// std::runtime_error.
ParticleArrays LoadSnapshot(const SnapshotRef& s, const std::vector<std::string>& only = {});

}  // namespace nigori
