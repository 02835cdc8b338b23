#pragma once
/// Checkpoints: everything the next step of a Simulation reads (every State field of the
/// particle registry, by name, and the SimulationCounters), with the resolved case text, in a
/// small versioned container with a checksum. The layout is described in checkpoint_format.h.
///
/// Restoring: build a Simulation from the case (CaseText(), possibly with changed physics),
/// then RestoreCheckpoint() overwrites its State fields and counters; derived data is rebuilt,
/// so the next Step() continues bit for bit. The case text is opaque here (no TOML in
/// nigori_replay); parsing it and deciding which settings may change is the caller's job.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/simulation.h"

namespace nigori {

/// A checkpoint that cannot be read, is damaged or does not fit: what() is
/// "FILE: PROBLEM"; nothing was changed when it is thrown.
class CheckpointError : public std::runtime_error {
  public:
    CheckpointError(std::string file, std::string problem);
    const std::string& File() const { return file; }        ///< the checkpoint it is about
    const std::string& Problem() const { return problem; }  ///< the problem, without the file

  private:
    std::string file, problem;
};

/// Element type of a stored field (the alternatives of FieldInfo::data).
enum class FieldElement : std::uint8_t {
    Scalar = 1,  ///< one Real (header real_bytes wide)
    Vector = 2,  ///< a Vec2: two Reals
    UInt8 = 3,   ///< std::uint8_t
    Int32 = 4    ///< std::int32_t
};

/// "real", "vec2", "uint8", "int32".
const char* FieldElementName(FieldElement e);

/// One State field as stored: its raw bytes (native endianness, count elements).
struct StoredField {
    std::string name;  ///< registry name, e.g. "velocity"
    std::string unit;  ///< registry unit (informative; not checked on restore)
    FieldElement element = FieldElement::Scalar;
    std::uint64_t count = 0;  ///< elements (= particles)
    std::string bytes;        ///< count * element size bytes
};

/// One setting a branch changed: value path and TOML text before and after.
struct KeyChangeRecord {
    std::string key;   ///< e.g. "sediment.model"
    std::string from;  ///< e.g. "\"model_2\""
    std::string to;
};

/// The checkpoint a run was branched from (recorded in every checkpoint of the branch).
struct CheckpointParent {
    std::string checkpoint;       ///< absolute path of the parent checkpoint
    std::uint64_t stateHash = 0;  ///< its Simulation::StateHash()
    std::uint64_t fileHash = 0;   ///< its checksum (XXH3-64 of the file, the trailer)
    double time = 0;              ///< s, its simulated time
    std::int64_t step = 0;
    std::vector<KeyChangeRecord> changes;  ///< settings the branch changed
};

/// The decoded contents of a checkpoint file.
struct Checkpoint {
    std::uint32_t formatVersion = 0;
    std::string writer;           ///< "nigori 0.1.0": the program that wrote it
    std::string caseText;         ///< the resolved case (TOML), opaque here
    SimulationCounters counters;  ///< time, step, controller memory, budgets
    std::uint64_t stateHash = 0;  ///< Simulation::StateHash() when it was written
    std::uint64_t particleCount = 0;
    std::optional<CheckpointParent> parent;
    std::vector<StoredField> fields;  ///< every State field, in registry order
    std::uint64_t checksum = 0;       ///< the file's trailer (set by Encode/Decode)
};

/// The state of sim as a checkpoint (writer = this nigori). It makes the state a restart
/// point (Simulation::MarkRestartPoint), so that sim and a simulation restored from the
/// checkpoint take the same next step; the run layer captures only where sim already is one.
Checkpoint CaptureCheckpoint(const Simulation& sim, std::string caseText,
                             std::optional<CheckpointParent> parent = std::nullopt);

/// The bytes of the checkpoint file (sets c.checksum as a side result when non-null).
std::string EncodeCheckpoint(const Checkpoint& c, std::uint64_t* checksum = nullptr);

/// Decodes and verifies the bytes of a checkpoint file; fileName names it in errors.
/// Throws CheckpointError: truncated, wrong magic, checksum mismatch, unsupported format
/// version (the message says which nigori wrote it), other Real size or endianness, damaged
/// payload.
Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& fileName);

/// Writes atomically: a temporary file next to path, fsync, rename, fsync of the directory.
/// Throws CheckpointError on an I/O error (no partial file is left at path).
void WriteCheckpointFile(const Checkpoint& c, const std::string& path);

/// Reads and decodes a file. Throws CheckpointError (cannot open, or as DecodeCheckpoint).
Checkpoint ReadCheckpointFile(const std::string& path);

/// Overwrites the State fields and counters of sim with the checkpoint's and rebuilds the
/// derived data (Simulation::Restore). sim must have been built from the checkpoint's case
/// (state-describing settings unchanged). Everything is checked first and sim is left as it
/// was if anything does not fit: the particle count, the set of State fields (by name: a
/// missing or extra one), each field's element type and length, and that wall and dummy
/// particles and ids are those this case builds (else: a checkpoint of another case).
/// Afterwards sim.StateHash() must equal the stored hash. Throws CheckpointError.
void RestoreCheckpoint(const Checkpoint& c, Simulation& sim, const std::string& fileName);

/// What `nigori inspect` reports: the fixed header (readable even when the file is damaged)
/// and, when the file verifies, the decoded checkpoint.
struct CheckpointSummary {
    bool headerOk = false;  ///< magic and header complete
    std::uint32_t formatVersion = 0;
    unsigned realBytes = 0;  ///< sizeof(Real) of the writer
    bool bigEndian = false;  ///< payload byte order of the writer
    std::string writer;
    std::int64_t step = 0;
    double time = 0;  ///< s
    std::uint64_t particleCount = 0;
    std::uint64_t stateHash = 0;
    std::uint64_t fileBytes = 0;
    bool checksumOk = false;               ///< the trailer matches the contents
    std::uint64_t checksum = 0;            ///< the stored trailer (0 if absent)
    std::string problem;                   ///< "" if the file is a valid checkpoint for this build
    std::optional<Checkpoint> checkpoint;  ///< decoded, when problem is ""
};

/// Never throws for a bad file (only the problem is set); cannot-open is a problem too.
CheckpointSummary InspectCheckpointFile(const std::string& path);

/// Only the fixed header (the first bytes of the file; the checksum is not verified, and
/// checkpoint stays empty): cheap, for listings. problem is set if the header is incomplete
/// or the magic is wrong.
CheckpointSummary ReadCheckpointHeader(const std::string& path);

/// 16 lower-case hex digits.
std::string HashText(std::uint64_t h);

/// XXH3-64 of bytes (the checksum function of the format).
std::uint64_t Checksum(const void* data, std::size_t bytes);

}  // namespace nigori
