#pragma once
/// HDF5 field snapshots of every registry field, plus an XDMF index that ParaView opens as a
/// time series.
#include <cstdint>
#include <string>
#include <vector>

#include "core/particles.h"

namespace nigori {

/// One dataset of a field file as the XDMF index describes it.
struct XdmfArray {
    std::string name;      ///< dataset name at the file root, e.g. "velocity"
    int components = 1;    ///< 1 (scalar, dataset N) or 2 (vector, dataset N x 2)
    bool integer = false;  ///< Int (else Float)
    int precision = 8;     ///< bytes per value in the file
};

/// One field file as listed in the XDMF temporal collection.
struct XdmfGrid {
    std::int64_t step = 0;
    double time = 0;  ///< s
    std::int64_t numPoints = 0;
    std::string fileName;           ///< relative to the XDMF file, e.g. "fields_00000010.h5"
    std::vector<XdmfArray> arrays;  ///< every dataset except /position and /connectivity
};

/// Writes `fieldsDir/fields_<step, 8 digits>.h5` and keeps `fieldsDir/fields.xmf` up to date.
///
/// Each file holds, at its root, one dataset per registry field (Real -> float64 [N],
/// Vec2 -> float64 [N x 2], uint8 and int32 -> int32 [N]), each with a string attribute
/// `unit`; an int32 dataset `/connectivity` = 0..N-1 (ParaView's Xdmf3 reader needs it for
/// Polyvertex cells); and the root attributes `time` (float64, s) and `step` (int64).
/// Files are built in memory (HDF5's core driver, so HDF5 itself never writes to the disk) and
/// written under a temporary name, then renamed: a listed file is always complete, and a failed
/// write (a full disk) removes the temporary file and leaves every earlier file as it was. While
/// it writes, a snapshot takes up to twice the file's size in memory (HDF5's image and its copy).
///
/// The XDMF file is a Temporal collection of Uniform Polyvertex grids (Geometry XY from
/// /position; Scalar or Vector node attributes), with file references relative to the XDMF
/// file, rewritten atomically (temporary file + rename) after every Write().
///
/// Resuming: the constructor rebuilds the listing from the fields_*.h5 files already in
/// fieldsDir (reading their `time` attribute and datasets), so a run that continues in the
/// same directory appends to what an earlier run wrote. Writing step s drops listed steps
/// greater than s from the index (they are superseded); their files are left on disk.
class FieldWriter {
  public:
    /// Creates fieldsDir if needed and scans it for earlier field files (unreadable ones are
    /// skipped with a warning). Throws std::runtime_error if the directory cannot be made.
    explicit FieldWriter(std::string fieldsDir);

    /// Write one snapshot (time in s) and rewrite the XDMF index. Throws std::runtime_error
    /// on an HDF5 or file-system error.
    void Write(ParticleArrays& p, double time, std::int64_t step);

    /// For a resumed run: removes the listed snapshots after step (their files too) and
    /// rewrites the XDMF index, so the listing matches the checkpoint the run continues from.
    /// Returns how many were removed.
    int DropAfter(std::int64_t step);

    /// File name of the snapshot of a step, e.g. "fields_00000042.h5".
    static std::string FileName(std::int64_t step);
    /// Whether name is such a file name; if so, its step.
    static bool StepOfFileName(const std::string& name, std::int64_t& step);

    const std::string& Directory() const { return dir; }
    std::string XdmfPath() const;                                 ///< fieldsDir/fields.xmf
    const std::vector<XdmfGrid>& Grids() const { return grids; }  ///< in step order

    /// The XDMF document for a list of grids (what Write() stores in fields.xmf).
    static std::string XdmfDocument(const std::vector<XdmfGrid>& grids);

  private:
    void Scan();
    void WriteXdmf() const;

    std::string dir;
    std::vector<XdmfGrid> grids;
};

}  // namespace nigori
