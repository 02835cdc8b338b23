#pragma once
/// The checkpoint container, version 6 (reads 1 to 6).
///
/// Design note
/// - A fixed header (72 bytes, integers little-endian whatever the host), then the payload,
///   then an 8-byte trailer: XXH3-64 of every byte before it (header + payload), LE.
///
///     offset size  field
///     0      8     magic "NIGORICK"
///     8      4     format_version (u32)
///     12     1     real_bytes: sizeof(Real) of the writer (8 double, 4 float)
///     13     1     endianness of the payload: 1 little, 2 big
///     14     2     reserved, 0
///     16     16    writer: "nigori X.Y.Z", ASCII, NUL-padded
///     32     8     step (i64)
///     40     8     time (IEEE-754 double, s)
///     48     8     particle count (u64)
///     56     8     state hash (u64, Simulation::StateHash)
///     64     8     payload_bytes (u64)
///     72     N     payload: a cereal BinaryArchive (native byte order, see endianness)
///     72+N   8     checksum
///
///   The payload is, in order: the resolved case text (string); the SimulationCounters
///   (counters_archive.h; version 2 adds frontPassTime after sedimentRetired, version 3 the energy
///   budget after that, eleven reals, version 4 the four buoyant work terms after those, version 5
///   the grain-size classes' budget references: a u64 count, then the reals, version 6 the
///   inlets' counters: inflowParticles (i64), sedimentInflow (real), a u64 count and each
///   class's inflow); with an inlet the particle count grows as its buffer makes fluid; with
///   grain-size classes the State fields include concentration_<class> and deposit_<class>; the
///   state hash and particle count again; the parent (a flag, then checkpoint path, state hash,
///   file hash, time, step and the changed keys as (key, from, to) strings); the number of fields,
///   then per State field of the registry: name, unit, element type (u8, FieldElement), count (u64)
///   and count * element-size raw bytes. Strings are cereal's: a u64 length, then the bytes.
/// - Invariant across versions: magic, format_version, writer, payload_bytes and the trailing
///   checksum stay where they are, so any version's file can be verified and its version and
///   writer named. The rest of the header and the payload may change with the version.
/// - Version rule: any change of what is stored or how bumps CheckpointFormatVersion.
///   A reader decodes every version from CheckpointOldestReadable to the current one
///   (converting as needed); older or newer files are refused with a message that names the
///   version and the nigori that wrote them. Lowering CheckpointOldestReadable is a
///   deliberate, documented break.
/// - Checks on reading, in this order (the first failing one is reported): complete header
///   and magic; file size = 80 + payload_bytes (truncated or trailing bytes); checksum;
///   format version; real_bytes = sizeof(Real); endianness; payload decodes exactly (every
///   length is checked against the bytes left before anything is allocated).
#include <cstddef>
#include <cstdint>

namespace nigori::checkpointformat {

inline constexpr char Magic[8] = {'N', 'I', 'G', 'O', 'R', 'I', 'C', 'K'};
inline constexpr std::uint32_t Version = 7;
inline constexpr std::uint32_t OldestReadable = 1;

inline constexpr std::size_t OffsetVersion = 8;
inline constexpr std::size_t OffsetRealBytes = 12;
inline constexpr std::size_t OffsetEndianness = 13;
inline constexpr std::size_t OffsetReserved = 14;
inline constexpr std::size_t OffsetWriter = 16;
inline constexpr std::size_t WriterBytes = 16;
inline constexpr std::size_t OffsetStep = 32;
inline constexpr std::size_t OffsetTime = 40;
inline constexpr std::size_t OffsetParticles = 48;
inline constexpr std::size_t OffsetStateHash = 56;
inline constexpr std::size_t OffsetPayloadBytes = 64;
inline constexpr std::size_t HeaderBytes = 72;
inline constexpr std::size_t ChecksumBytes = 8;
static_assert(OffsetPayloadBytes + 8 == HeaderBytes);

inline constexpr std::uint8_t LittleEndian = 1;
inline constexpr std::uint8_t BigEndian = 2;

}  // namespace nigori::checkpointformat

namespace nigori {
/// The format version this nigori writes.
inline constexpr std::uint32_t CheckpointFormatVersion = checkpointformat::Version;
}  // namespace nigori
