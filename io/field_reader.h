#pragma once
/// Reading the HDF5 field files of field_writer.h back into particle arrays, by dataset name
/// from the field registry.
#include <cstdint>
#include <string>
#include <vector>

#include "core/particles.h"

namespace nigori {

/// One field file: where it is and the simulated time it holds.
struct FieldFileInfo {
    std::string path;
    std::int64_t step = 0;
    double time = 0;  ///< s, root attribute `time`
};

/// The fields_<step>.h5 files of a directory in step order, each with its time. Unreadable
/// files are skipped with a warning. Throws std::runtime_error if dir cannot be listed.
std::vector<FieldFileInfo> ListFieldFiles(const std::string& dir);

/// The time and step attributes of a field file. Throws std::runtime_error.
FieldFileInfo ReadFieldFileInfo(const std::string& path);

/// A field file as particle arrays: the particle count from /position, then each registry
/// field from the dataset of its name (Real: float64 [N]; Vec2: float64 [N x 2]; uint8 and
/// int32 fields: integer [N]). Registry fields without a dataset keep the defaults of
/// ParticleArrays::Add (files written before a field existed); other datasets are ignored.
/// only: read just these fields (plus position and type); empty reads all.
/// Throws std::runtime_error naming the file and dataset on a read error or a wrong shape.
ParticleArrays ReadFieldFile(const std::string& path, const std::vector<std::string>& only = {});

}  // namespace nigori
