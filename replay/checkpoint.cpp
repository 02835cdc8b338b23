// Checkpoint container: encode, decode with every check of checkpoint_format.h, atomic file
// writing, and restoring a Simulation.
#include "replay/checkpoint.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <bit>
#include <cereal/archives/binary.hpp>
#include <cereal/types/string.hpp>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <streambuf>
#include <type_traits>
#include <variant>

#include "replay/checkpoint_format.h"
#include "replay/counters_archive.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace nigori {

namespace fmtck = checkpointformat;
namespace fs = std::filesystem;

namespace {

static_assert(sizeof(Vec2) == 2 * sizeof(Real), "Vec2 arrays must be contiguous Real pairs");
static_assert(std::endian::native == std::endian::little ||
              std::endian::native == std::endian::big);

constexpr std::uint8_t NativeEndianness =
    std::endian::native == std::endian::little ? fmtck::LittleEndian : fmtck::BigEndian;

constexpr std::size_t TotalBytes(std::uint64_t payload) {
    return fmtck::HeaderBytes + static_cast<std::size_t>(payload) + fmtck::ChecksumBytes;
}

void PutLE(std::string& out, std::size_t offset, std::uint64_t v, std::size_t bytes) {
    for (std::size_t k = 0; k < bytes; ++k) {
        out[offset + k] = static_cast<char>((v >> (8 * k)) & 0xffu);
    }
}

std::uint64_t GetLE(const std::string& in, std::size_t offset, std::size_t bytes) {
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < bytes; ++k) {
        v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[offset + k])) << (8 * k);
    }
    return v;
}

/// The writer field as printable text (a damaged or foreign file may hold anything).
std::string WriterText(const std::string& bytes) {
    std::string out;
    for (std::size_t k = 0; k < fmtck::WriterBytes; ++k) {
        const char ch = bytes[fmtck::OffsetWriter + k];
        if (ch == '\0') break;
        out += (ch >= 0x20 && ch < 0x7f) ? ch : '?';
    }
    return out.empty() ? "an unknown program" : out;
}

std::string ThisWriter() { return "nigori " NIGORI_VERSION; }

std::size_t ElementBytes(FieldElement e, std::size_t realBytes) {
    switch (e) {
        case FieldElement::Scalar:
            return realBytes;
        case FieldElement::Vector:
            return 2 * realBytes;
        case FieldElement::UInt8:
            return 1;
        case FieldElement::Int32:
            return 4;
    }
    return 0;
}

template <class V>
constexpr FieldElement ElementOf() {
    using T = typename V::value_type;
    if constexpr (std::is_same_v<T, Real>) {
        return FieldElement::Scalar;
    } else if constexpr (std::is_same_v<T, Vec2>) {
        return FieldElement::Vector;
    } else if constexpr (std::is_same_v<T, std::uint8_t>) {
        return FieldElement::UInt8;
    } else {
        static_assert(std::is_same_v<T, std::int32_t>,
                      "a new field element type: add it to FieldElement (format version bump)");
        return FieldElement::Int32;
    }
}

/// A read-only stream buffer over bytes that knows how far it has been read.
class SpanBuf : public std::streambuf {
  public:
    SpanBuf(const char* data, std::size_t size) {
        char* p = const_cast<char*>(data);  // the get area is only read
        setg(p, p, p + size);
    }
    std::size_t Left() const { return static_cast<std::size_t>(egptr() - gptr()); }
};

/// Bounded reads of the payload: every length is checked against the bytes left before
/// anything is allocated, so a damaged or hostile file cannot make it allocate much.
class PayloadReader {
  public:
    PayloadReader(const char* data, std::size_t size) : buf(data, size), stream(&buf), ar(stream) {}

    template <class T>
    T Value() {
        T v{};
        ar(v);
        return v;
    }
    std::uint64_t Length(std::uint64_t elementBytes, const char* what) {
        const auto n = Value<std::uint64_t>();
        if (elementBytes > 0 && n > buf.Left() / elementBytes) {
            throw std::runtime_error(
                fmt::format("{}: length {} exceeds the {} bytes left", what, n, buf.Left()));
        }
        return n;
    }
    std::string String(const char* what) {
        std::string s(Length(1, what), '\0');
        if (!s.empty()) ar(cereal::binary_data(s.data(), s.size()));
        return s;
    }
    bool Flag(const char* what) {
        const auto v = Value<std::uint8_t>();
        if (v > 1) throw std::runtime_error(fmt::format("{}: {} is not 0 or 1", what, v));
        return v == 1;
    }
    /// Fills s (already sized within the bytes left) with raw bytes.
    void Bytes(std::string& s) {
        if (!s.empty()) ar(cereal::binary_data(s.data(), s.size()));
    }
    void Counters(SimulationCounters& c, std::uint32_t version) { LoadCounters(ar, c, version); }
    std::size_t Left() const { return buf.Left(); }

  private:
    SpanBuf buf;
    std::istream stream;
    cereal::BinaryInputArchive ar;
};

std::string EncodePayload(const Checkpoint& c) {
    std::ostringstream os(std::ios::binary);
    {
        cereal::BinaryOutputArchive ar(os);
        ar(c.caseText);
        ar(c.counters);
        ar(c.stateHash, c.particleCount);
        ar(static_cast<std::uint8_t>(c.parent ? 1 : 0));
        if (c.parent) {
            const CheckpointParent& p = *c.parent;
            ar(p.checkpoint, p.stateHash, p.fileHash, p.time, p.step);
            ar(static_cast<std::uint64_t>(p.changes.size()));
            for (const KeyChangeRecord& k : p.changes) ar(k.key, k.from, k.to);
        }
        ar(static_cast<std::uint64_t>(c.fields.size()));
        for (const StoredField& f : c.fields) {
            ar(f.name, f.unit, static_cast<std::uint8_t>(f.element), f.count);
            ar(cereal::binary_data(f.bytes.data(), f.bytes.size()));
        }
    }
    return std::move(os).str();
}

void DecodePayload(const char* data, std::size_t size, std::size_t realBytes, std::uint32_t version,
                   Checkpoint& c) {
    PayloadReader in(data, size);
    c.caseText = in.String("case text");
    in.Counters(c.counters, version);
    c.stateHash = in.Value<std::uint64_t>();
    c.particleCount = in.Value<std::uint64_t>();
    if (in.Flag("parent flag")) {
        CheckpointParent p;
        p.checkpoint = in.String("parent checkpoint");
        p.stateHash = in.Value<std::uint64_t>();
        p.fileHash = in.Value<std::uint64_t>();
        p.time = in.Value<double>();
        p.step = in.Value<std::int64_t>();
        const std::uint64_t changes = in.Length(24, "parent changes");
        for (std::uint64_t k = 0; k < changes; ++k) {
            KeyChangeRecord r;
            r.key = in.String("changed key");
            r.from = in.String("changed key");
            r.to = in.String("changed key");
            p.changes.push_back(std::move(r));
        }
        c.parent = std::move(p);
    }
    const std::uint64_t fields = in.Length(25, "field count");
    for (std::uint64_t k = 0; k < fields; ++k) {
        StoredField f;
        f.name = in.String("field name");
        f.unit = in.String("field unit");
        const auto element = in.Value<std::uint8_t>();
        if (element < 1 || element > 4) {
            throw std::runtime_error(
                fmt::format("field '{}': unknown element type {}", f.name, element));
        }
        f.element = static_cast<FieldElement>(element);
        const std::size_t bytes = ElementBytes(f.element, realBytes);
        f.count = in.Length(bytes, "field length");
        f.bytes = std::string(static_cast<std::size_t>(f.count) * bytes, '\0');
        in.Bytes(f.bytes);
        c.fields.push_back(std::move(f));
    }
    if (in.Left() != 0) {
        throw std::runtime_error(fmt::format("{} bytes left over after the last field", in.Left()));
    }
}

[[noreturn]] void Fail(const std::string& file, const std::string& problem) {
    throw CheckpointError(file, problem);
}

/// Reads a whole file; throws CheckpointError if it cannot.
std::string ReadAll(const std::string& path) {
    // O_NONBLOCK: opening a FIFO would otherwise wait for a writer forever (issue 15 item 13);
    // it changes nothing for a regular file.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0) Fail(path, fmt::format("cannot open: {}", std::strerror(errno)));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        const int err = errno;
        ::close(fd);
        Fail(path, fmt::format("cannot read: {}", std::strerror(err)));
    }
    if (!S_ISREG(st.st_mode)) {
        ::close(fd);
        Fail(path, S_ISDIR(st.st_mode) ? "is a directory, not a checkpoint file"
                                       : "is not a regular file (a FIFO, device or socket), not "
                                         "a checkpoint file");
    }
    std::string out;
    char chunk[1 << 16];
    // The header first: a file larger than the checkpoint its header announces (issue 15 item
    // 5: an 8 GB file where a checkpoint should be ran out of memory) is refused before the
    // rest is read; a file that is no checkpoint at all is not read past its header.
    const auto fileBytes = static_cast<std::uint64_t>(st.st_size);
    while (out.size() < fmtck::HeaderBytes) {
        const ssize_t n = ::read(fd, chunk, fmtck::HeaderBytes - out.size());
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        out.append(chunk, static_cast<std::size_t>(n));
    }
    if (out.size() < fmtck::HeaderBytes ||
        std::memcmp(out.data(), fmtck::Magic, sizeof fmtck::Magic) != 0) {
        ::close(fd);
        return out;  // DecodeCheckpoint says what is wrong with it
    }
    const std::uint64_t announced = TotalBytes(GetLE(out, fmtck::OffsetPayloadBytes, 8));
    if (fileBytes > announced) {
        ::close(fd);
        Fail(path, fmt::format("damaged: {} bytes, but its header announces {} (trailing bytes, "
                               "or a damaged header)",
                               fileBytes, announced));
    }
    try {
        out.reserve(static_cast<std::size_t>(fileBytes));
    } catch (const std::exception&) {
        ::close(fd);
        Fail(path, fmt::format("cannot read its {} bytes into memory", fileBytes));
    }
    for (;;) {
        const ssize_t n = ::read(fd, chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            Fail(path, fmt::format("cannot read: {}", std::strerror(err)));
        }
        if (n == 0) break;
        out.append(chunk, static_cast<std::size_t>(n));
    }
    ::close(fd);
    return out;
}

/// Writes all bytes to fd; false on error (errno set).
bool WriteAll(int fd, const char* data, std::size_t size) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        data += n;
        size -= static_cast<std::size_t>(n);
    }
    return true;
}

/// The particle-set check of RestoreCheckpoint: a stored type/id array against the built one.
/// A built fluid particle may have retired, an inlet's buffer particle have become fluid (and
/// retired); stored particles beyond the built ones were made by an inlet (inflow, fluid or
/// retired, with their index as id).
void CheckParticleSet(const std::string& file, const std::vector<std::uint8_t>& builtType,
                      const std::string& storedType, const std::vector<std::int32_t>& builtId,
                      const std::string& storedId) {
    const auto typeName = [](std::uint8_t t) -> std::string {
        switch (static_cast<ParticleType>(t)) {
            case ParticleType::Fluid:
                return "fluid";
            case ParticleType::Wall:
                return "wall";
            case ParticleType::Dummy:
                return "dummy";
            case ParticleType::Retired:
                return "retired";
            case ParticleType::Inflow:
                return "inflow";
        }
        return fmt::format("type {}", t);
    };
    const auto fluid = static_cast<std::uint8_t>(ParticleType::Fluid);
    const auto retired = static_cast<std::uint8_t>(ParticleType::Retired);
    const auto inflow = static_cast<std::uint8_t>(ParticleType::Inflow);
    for (std::size_t i = 0; i < storedType.size(); ++i) {
        const auto stored = static_cast<std::uint8_t>(storedType[i]);
        std::int32_t id = 0;
        std::memcpy(&id, storedId.data() + 4 * i, 4);
        if (i >= builtType.size()) {
            if ((stored != fluid && stored != retired && stored != inflow) ||
                id != static_cast<std::int32_t>(i)) {
                Fail(file, fmt::format("particle {} (beyond the {} this case makes) is {} with id "
                                       "{}, not one an inlet made: the checkpoint is damaged or "
                                       "from another case",
                                       i, builtType.size(), typeName(stored), id));
            }
            continue;
        }
        const std::uint8_t built = builtType[i];
        const bool fits = stored == built || (built == fluid && stored == retired) ||
                          (built == inflow && (stored == fluid || stored == retired));
        if (!fits) {
            Fail(file, fmt::format("particle {} is {} in the checkpoint but {} in this case: the "
                                   "checkpoint is from another case (or other geometry)",
                                   i, typeName(stored), typeName(built)));
        }
        if (id != builtId[i]) {
            Fail(file, fmt::format("particle {} has id {} in the checkpoint but {} in this case: "
                                   "the checkpoint is from another case",
                                   i, id, builtId[i]));
        }
    }
}

}  // namespace

CheckpointError::CheckpointError(std::string file_, std::string problem_)
    : std::runtime_error(file_ + ": " + problem_),
      file(std::move(file_)),
      problem(std::move(problem_)) {}

const char* FieldElementName(FieldElement e) {
    switch (e) {
        case FieldElement::Scalar:
            return "real";
        case FieldElement::Vector:
            return "vec2";
        case FieldElement::UInt8:
            return "uint8";
        case FieldElement::Int32:
            return "int32";
    }
    return "unknown";
}

std::string HashText(std::uint64_t h) { return fmt::format("{:016x}", h); }

std::uint64_t Checksum(const void* data, std::size_t bytes) {
    return static_cast<std::uint64_t>(XXH3_64bits(data, bytes));
}

Checkpoint CaptureCheckpoint(const Simulation& sim, std::string caseText,
                             std::optional<CheckpointParent> parent) {
    sim.MarkRestartPoint();
    Checkpoint c;
    c.formatVersion = CheckpointFormatVersion;
    c.writer = ThisWriter();
    c.caseText = std::move(caseText);
    c.counters = sim.Counters();
    c.stateHash = sim.StateHash();
    c.particleCount = sim.Particles().Size();
    c.parent = std::move(parent);
    // Fields() hands out mutable pointers; they are only read here.
    auto& particles = const_cast<ParticleArrays&>(sim.Particles());
    for (const FieldInfo& f : particles.Fields()) {
        if (f.kind != FieldKind::State) continue;
        std::visit(
            [&](auto* v) {
                using V = std::remove_pointer_t<decltype(v)>;
                StoredField s;
                s.name = f.name;
                s.unit = f.unit;
                s.element = ElementOf<V>();
                s.count = v->size();
                s.bytes.assign(reinterpret_cast<const char*>(v->data()),
                               v->size() * sizeof(typename V::value_type));
                c.fields.push_back(std::move(s));
            },
            f.data);
    }
    return c;
}

std::string EncodeCheckpoint(const Checkpoint& c, std::uint64_t* checksum) {
    const std::string payload = EncodePayload(c);
    std::string out(fmtck::HeaderBytes, '\0');
    std::memcpy(out.data(), fmtck::Magic, sizeof fmtck::Magic);
    PutLE(out, fmtck::OffsetVersion, CheckpointFormatVersion, 4);
    PutLE(out, fmtck::OffsetRealBytes, sizeof(Real), 1);
    PutLE(out, fmtck::OffsetEndianness, NativeEndianness, 1);
    PutLE(out, fmtck::OffsetReserved, 0, 2);
    const std::string writer = c.writer.empty() ? ThisWriter() : c.writer;
    std::memcpy(out.data() + fmtck::OffsetWriter, writer.data(),
                std::min(writer.size(), fmtck::WriterBytes));
    PutLE(out, fmtck::OffsetStep, static_cast<std::uint64_t>(c.counters.step), 8);
    PutLE(out, fmtck::OffsetTime,
          std::bit_cast<std::uint64_t>(static_cast<double>(c.counters.time)), 8);
    PutLE(out, fmtck::OffsetParticles, c.particleCount, 8);
    PutLE(out, fmtck::OffsetStateHash, c.stateHash, 8);
    PutLE(out, fmtck::OffsetPayloadBytes, payload.size(), 8);
    out += payload;
    const std::uint64_t sum = Checksum(out.data(), out.size());
    out.resize(out.size() + fmtck::ChecksumBytes);
    PutLE(out, out.size() - fmtck::ChecksumBytes, sum, 8);
    if (checksum != nullptr) *checksum = sum;
    return out;
}

Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& file) {
    const std::size_t size = bytes.size();
    const std::size_t minimum = fmtck::HeaderBytes + fmtck::ChecksumBytes;
    const std::size_t magicBytes = sizeof fmtck::Magic;
    if (std::memcmp(bytes.data(), fmtck::Magic, std::min(size, magicBytes)) != 0) {
        Fail(file, "not a nigori checkpoint (wrong magic: it does not start with \"NIGORICK\")");
    }
    if (size < minimum) {
        Fail(file, fmt::format("truncated: {} bytes, shorter than the {}-byte header and checksum",
                               size, minimum));
    }
    const std::uint64_t payloadBytes = GetLE(bytes, fmtck::OffsetPayloadBytes, 8);
    if (payloadBytes > size - minimum) {
        Fail(file, fmt::format("truncated: {} bytes, but its header announces a {}-byte payload "
                               "(a damaged header, or the end of the file is missing)",
                               size, payloadBytes));
    }
    if (size != TotalBytes(payloadBytes)) {
        Fail(file, fmt::format("damaged: {} bytes, but its header announces {} (trailing bytes, "
                               "or a damaged header)",
                               size, TotalBytes(payloadBytes)));
    }
    const std::uint64_t stored = GetLE(bytes, size - fmtck::ChecksumBytes, 8);
    const std::uint64_t computed = Checksum(bytes.data(), size - fmtck::ChecksumBytes);
    if (stored != computed) {
        Fail(file, fmt::format("checksum mismatch (stored {}, computed {}): the file is damaged",
                               HashText(stored), HashText(computed)));
    }
    const auto version = static_cast<std::uint32_t>(GetLE(bytes, fmtck::OffsetVersion, 4));
    const std::string writer = WriterText(bytes);
    if (version > fmtck::Version) {
        Fail(file,
             fmt::format("format version {} is newer than this nigori ({}) reads (versions "
                         "{} to {}); it was written by {}: use that nigori or a later one",
                         version, NIGORI_VERSION, fmtck::OldestReadable, fmtck::Version, writer));
    }
    if (version < fmtck::OldestReadable) {
        Fail(file,
             fmt::format("format version {} (written by {}) is no longer read by this "
                         "nigori ({}), which reads versions {} to {}",
                         version, writer, NIGORI_VERSION, fmtck::OldestReadable, fmtck::Version));
    }
    const auto realBytes = static_cast<std::size_t>(GetLE(bytes, fmtck::OffsetRealBytes, 1));
    if (realBytes != sizeof(Real)) {
        Fail(file, fmt::format("written by a build with {}-byte Real ({}); this build uses "
                               "{}-byte Real: read it with a build of the same NIGORI_REAL_FLOAT",
                               realBytes, writer, sizeof(Real)));
    }
    const auto endianness = static_cast<std::uint8_t>(GetLE(bytes, fmtck::OffsetEndianness, 1));
    if (endianness != NativeEndianness) {
        const auto name = [](std::uint8_t e) {
            return e == fmtck::LittleEndian ? "little-endian"
                                            : (e == fmtck::BigEndian ? "big-endian" : "unknown");
        };
        Fail(file, fmt::format("its payload is {} ({}); this machine is {}", name(endianness),
                               writer, name(NativeEndianness)));
    }

    Checkpoint c;
    c.formatVersion = version;
    c.writer = writer;
    c.checksum = stored;
    try {
        DecodePayload(bytes.data() + fmtck::HeaderBytes, static_cast<std::size_t>(payloadBytes),
                      realBytes, version, c);
    } catch (const std::exception& e) {  // cereal::Exception or a length check
        Fail(file, fmt::format("damaged payload: {}", e.what()));
    }
    // Compared as bits: no floating-point operation on what may be a signalling NaN.
    if (!std::isfinite(c.counters.time) || !std::isfinite(c.counters.lastDt)) {
        Fail(file, "damaged: the stored time or time step is not finite");
    }
    const auto step = static_cast<std::int64_t>(GetLE(bytes, fmtck::OffsetStep, 8));
    const std::uint64_t timeBits = GetLE(bytes, fmtck::OffsetTime, 8);
    if (step != c.counters.step ||
        timeBits != std::bit_cast<std::uint64_t>(static_cast<double>(c.counters.time)) ||
        GetLE(bytes, fmtck::OffsetParticles, 8) != c.particleCount ||
        GetLE(bytes, fmtck::OffsetStateHash, 8) != c.stateHash) {
        Fail(file, "damaged: header and payload disagree on step, time, particles or state hash");
    }
    // Every field holds one value per particle: a count the fields do not carry (a header and
    // payload claiming 4.6e18 particles read as valid, issue 15 item 13) is damage.
    for (const StoredField& f : c.fields) {
        if (f.count != c.particleCount) {
            Fail(file,
                 fmt::format("damaged: field '{}' has {} values, but the checkpoint claims {} "
                             "particles",
                             f.name, f.count, c.particleCount));
        }
    }
    return c;
}

void WriteCheckpointFile(const Checkpoint& c, const std::string& path) {
    const std::string bytes = EncodeCheckpoint(c);
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) Fail(path, fmt::format("cannot create {}: {}", tmp, std::strerror(errno)));
    if (!WriteAll(fd, bytes.data(), bytes.size()) || ::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        ::unlink(tmp.c_str());
        Fail(path, fmt::format("cannot write {}: {}", tmp, std::strerror(err)));
    }
    if (::close(fd) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        Fail(path, fmt::format("cannot write {}: {}", tmp, std::strerror(err)));
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp.c_str());
        Fail(path, fmt::format("cannot rename {} to it: {}", tmp, std::strerror(err)));
    }
    // The rename itself survives a power cut once the directory is on disk.
    std::string dir = fs::path(path).parent_path().string();
    if (dir.empty()) dir = ".";
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

Checkpoint ReadCheckpointFile(const std::string& path) {
    return DecodeCheckpoint(ReadAll(path), path);
}

void RestoreCheckpoint(const Checkpoint& c, Simulation& sim, const std::string& file) {
    ParticleArrays& particles = sim.Particles();
    const std::size_t built = particles.Size();
    // An inlet adds particles as its buffer makes fluid: a state of such a case holds more.
    const bool grows = !sim.Settings().inlets.empty();
    if (c.particleCount != built && !(grows && c.particleCount > built)) {
        Fail(file, fmt::format("has {} particles, but this case makes {}: the checkpoint is from "
                               "another case (or other geometry or spacing)",
                               c.particleCount, built));
    }
    const std::size_t n = static_cast<std::size_t>(c.particleCount);
    std::map<std::string, const StoredField*> stored;
    for (const StoredField& f : c.fields) {
        if (!stored.emplace(f.name, &f).second) {
            Fail(file, fmt::format("field '{}' is stored twice", f.name));
        }
    }
    // Check everything before changing anything.
    std::map<std::string, const FieldInfo*> known;
    const std::vector<FieldInfo> fields = particles.Fields();
    for (const FieldInfo& f : fields) {
        if (f.kind != FieldKind::State) continue;
        known.emplace(f.name, &f);
        const auto found = stored.find(f.name);
        if (found == stored.end()) {
            Fail(file, fmt::format("has no State field '{}' (written by {}, which did not store "
                                   "it)",
                                   f.name, c.writer));
        }
        const StoredField& s = *found->second;
        const FieldElement expected = std::visit(
            [](auto* v) { return ElementOf<std::remove_pointer_t<decltype(v)>>(); }, f.data);
        if (s.element != expected) {
            Fail(file, fmt::format("field '{}' holds {} values, but this nigori's are {}", f.name,
                                   FieldElementName(s.element), FieldElementName(expected)));
        }
        if (s.count != n || s.bytes.size() != n * ElementBytes(s.element, sizeof(Real))) {
            Fail(file, fmt::format("field '{}' has {} values, but there are {} particles", f.name,
                                   s.count, n));
        }
    }
    for (const StoredField& s : c.fields) {
        if (known.count(s.name) == 0) {
            Fail(file, fmt::format("has a field '{}' that is not a State field of this nigori ({})",
                                   s.name, NIGORI_VERSION));
        }
    }
    CheckParticleSet(file, particles.type, stored.at("type")->bytes, particles.id,
                     stored.at("id")->bytes);
    // A valid run never checkpoints a non-finite value (it stops first).
    for (const StoredField& s : c.fields) {
        if (s.element != FieldElement::Scalar && s.element != FieldElement::Vector) continue;
        const std::size_t values = s.bytes.size() / sizeof(Real);
        for (std::size_t k = 0; k < values; ++k) {
            Real v;
            std::memcpy(&v, s.bytes.data() + k * sizeof(Real), sizeof(Real));
            if (!std::isfinite(v)) {
                Fail(file, fmt::format("field '{}' holds a non-finite value (particle {}): the "
                                       "checkpoint is damaged",
                                       s.name, k / (s.element == FieldElement::Vector ? 2 : 1)));
            }
        }
    }

    if (n != built) particles.Resize(n);
    for (const FieldInfo& f : particles.Fields()) {
        if (f.kind != FieldKind::State) continue;
        const StoredField& s = *stored.at(f.name);
        std::visit(
            [&](auto* v) {
                std::memcpy(static_cast<void*>(v->data()), s.bytes.data(), s.bytes.size());
            },
            f.data);
    }
    sim.Restore(c.counters);
    if (sim.StateHash() != c.stateHash) {
        Fail(file, fmt::format("the restored state hashes to {}, not to the stored {} (a bug: "
                               "please report it with this checkpoint)",
                               HashText(sim.StateHash()), HashText(c.stateHash)));
    }
}

namespace {

/// Fills the header fields of s from the first bytes of a file (fileBytes: its full size).
void ParseHeader(const std::string& bytes, std::uint64_t fileBytes, CheckpointSummary& s) {
    s.fileBytes = fileBytes;
    if (bytes.size() < fmtck::HeaderBytes ||
        std::memcmp(bytes.data(), fmtck::Magic, sizeof fmtck::Magic) != 0) {
        s.problem = bytes.size() >= sizeof fmtck::Magic &&
                            std::memcmp(bytes.data(), fmtck::Magic, sizeof fmtck::Magic) != 0
                        ? "not a nigori checkpoint (wrong magic)"
                        : "truncated: the header is incomplete";
        return;
    }
    s.headerOk = true;
    s.formatVersion = static_cast<std::uint32_t>(GetLE(bytes, fmtck::OffsetVersion, 4));
    s.realBytes = static_cast<unsigned>(GetLE(bytes, fmtck::OffsetRealBytes, 1));
    s.bigEndian = GetLE(bytes, fmtck::OffsetEndianness, 1) == fmtck::BigEndian;
    s.writer = WriterText(bytes);
    s.step = static_cast<std::int64_t>(GetLE(bytes, fmtck::OffsetStep, 8));
    s.time = std::bit_cast<double>(GetLE(bytes, fmtck::OffsetTime, 8));
    s.particleCount = GetLE(bytes, fmtck::OffsetParticles, 8);
    s.stateHash = GetLE(bytes, fmtck::OffsetStateHash, 8);
}

}  // namespace

CheckpointSummary ReadCheckpointHeader(const std::string& path) {
    CheckpointSummary s;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // FIFO: see ReadAll
    if (fd < 0) {
        s.problem = fmt::format("cannot open: {}", std::strerror(errno));
        return s;
    }
    struct stat st {};
    const bool ok = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
    std::string bytes(fmtck::HeaderBytes, '\0');
    std::size_t got = 0;
    while (ok && got < bytes.size()) {
        const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += static_cast<std::size_t>(n);
    }
    ::close(fd);
    if (!ok) {
        s.problem = "not a regular file";
        return s;
    }
    bytes.resize(got);
    ParseHeader(bytes, static_cast<std::uint64_t>(st.st_size), s);
    return s;
}

CheckpointSummary InspectCheckpointFile(const std::string& path) {
    CheckpointSummary s;
    std::string bytes;
    try {
        bytes = ReadAll(path);
    } catch (const CheckpointError& e) {
        s.problem = e.Problem();
        return s;
    }
    ParseHeader(bytes, bytes.size(), s);
    s.problem.clear();
    const std::size_t minimum = fmtck::HeaderBytes + fmtck::ChecksumBytes;
    if (s.headerOk) {
        const std::uint64_t payloadBytes = GetLE(bytes, fmtck::OffsetPayloadBytes, 8);
        if (bytes.size() >= minimum && payloadBytes <= bytes.size() - minimum &&
            bytes.size() == TotalBytes(payloadBytes)) {
            s.checksum = GetLE(bytes, bytes.size() - fmtck::ChecksumBytes, 8);
            s.checksumOk =
                s.checksum == Checksum(bytes.data(), bytes.size() - fmtck::ChecksumBytes);
        }
    }
    try {
        s.checkpoint = DecodeCheckpoint(bytes, path);
    } catch (const CheckpointError& e) {
        s.problem = e.Problem();
    }
    return s;
}

}  // namespace nigori
