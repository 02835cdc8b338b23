#pragma once
/// The checkpoint fuzzer of issue 15: byte-level mutants of a small checkpoint, most of them
/// with the payload length and the checksum made to fit again (as a hostile user would), so
/// that they reach the payload decoder, the case inside and the restore, not only the
/// checksum. `nigori inspect`, `nigori branch` and `nigori resume` of each must not crash, hang or
/// allocate beyond the limit, and every refusal must name the file. Deterministic as the case
/// fuzzer (case_fuzzer.h): mutant i of seed s is a function of (s, i, the base checkpoint).
#include <cstring>

#include "replay/checkpoint.h"
#include "replay/checkpoint_format.h"
#include "tests/support/case_fuzzer.h"

namespace nigori::fuzz {

/// Makes mutant `index` of `seed` from one checkpoint file's bytes.
class CheckpointMutator {
  public:
    explicit CheckpointMutator(std::string base, std::vector<KeyDoc> keys)
        : base_(std::move(base)), keys_(std::move(keys)) {}

    Mutant Make(std::uint64_t seed, std::uint64_t index) const {
        std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                          static_cast<std::uint32_t>(index),
                          static_cast<std::uint32_t>(index >> 32), 0x636b7074u};
        Rng rng(seq);
        Mutant m{base_, "checkpoint"};
        const std::size_t count = 1 + Pick(rng, 3);
        for (std::size_t k = 0; k < count; ++k) {
            m.description += "; ";
            m.description += Mutate(rng, m.text, seed, index);
        }
        if (Pick(rng, 4) != 0) {
            FitLengthAndChecksum(m.text);
            m.description += "; payload length and checksum fitted";
        }
        return m;
    }

    /// Sets payload_bytes to what the file holds and the trailer to the checksum of the bytes
    /// before it (nothing for a file shorter than header and trailer).
    static void FitLengthAndChecksum(std::string& bytes) {
        using namespace checkpointformat;
        if (bytes.size() < HeaderBytes + ChecksumBytes) return;
        PutU64(bytes, OffsetPayloadBytes, bytes.size() - HeaderBytes - ChecksumBytes);
        const std::size_t body = bytes.size() - ChecksumBytes;
        PutU64(bytes, body, Checksum(bytes.data(), body));
    }

  private:
    using Rng = std::mt19937_64;

    static std::size_t Pick(Rng& rng, std::size_t n) {
        return n == 0 ? 0 : static_cast<std::size_t>(rng() % n);
    }

    static void PutU64(std::string& bytes, std::size_t at, std::uint64_t v) {
        if (at + 8 > bytes.size()) return;
        for (int b = 0; b < 8; ++b) bytes[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
    }
    static std::uint64_t GetU64(const std::string& bytes, std::size_t at) {
        std::uint64_t v = 0;
        for (int b = 7; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(bytes[at + b]);
        return v;
    }

    static constexpr std::array<std::uint64_t, 12> ExtremeWords = {0,
                                                                   1,
                                                                   2,
                                                                   0x7fffffffull,
                                                                   0x80000000ull,
                                                                   0xffffffffull,
                                                                   0x100000000ull,
                                                                   1ull << 40,
                                                                   0x7fffffffffffffffull,
                                                                   0x8000000000000000ull,
                                                                   ~0ull,
                                                                   ~0ull - 7};

    static std::uint64_t DoubleBits(double d) {
        std::uint64_t v = 0;
        std::memcpy(&v, &d, 8);
        return v;
    }

    /// The resolved case text at the start of the payload: (offset of its u64 length, length),
    /// or (0, 0) when the bytes do not hold it.
    static std::pair<std::size_t, std::size_t> CaseText(const std::string& bytes) {
        const std::size_t at = checkpointformat::HeaderBytes;
        if (bytes.size() < at + 8) return {0, 0};
        const std::uint64_t n = GetU64(bytes, at);
        if (n > bytes.size() - at - 8) return {0, 0};
        return {at, static_cast<std::size_t>(n)};
    }

    std::string Mutate(Rng& rng, std::string& bytes, std::uint64_t seed,
                       std::uint64_t index) const {
        using namespace checkpointformat;
        switch (Pick(rng, 9)) {
            case 0: {  // flip bits anywhere
                if (bytes.empty()) return "no byte to flip";
                std::string what = "flip";
                for (std::size_t k = 0, n = 1 + Pick(rng, 4); k < n; ++k) {
                    const std::size_t byte = Pick(rng, bytes.size());
                    const int bit = static_cast<int>(Pick(rng, 8));
                    bytes[byte] =
                        static_cast<char>(static_cast<unsigned char>(bytes[byte]) ^ (1u << bit));
                    what += " bit " + std::to_string(bit) + " of byte " + std::to_string(byte);
                }
                return what;
            }
            case 1: {  // a header field to an extreme
                static constexpr std::array<std::size_t, 6> Fields = {
                    OffsetVersion,   OffsetStep,      OffsetTime,
                    OffsetParticles, OffsetStateHash, OffsetPayloadBytes};
                const std::size_t at = Fields[Pick(rng, Fields.size())];
                std::uint64_t v = ExtremeWords[Pick(rng, ExtremeWords.size())];
                if (at == OffsetTime) {
                    static constexpr std::array<double, 8> Times = {-1e300, 1e300,  -1.0, 0.0,
                                                                    1e-320, 4.5e15, -0.0, 1e9};
                    v = Pick(rng, 3) == 0 ? v : DoubleBits(Times[Pick(rng, Times.size())]);
                }
                if (at == OffsetVersion) {
                    if (bytes.size() >= at + 4) {
                        for (int b = 0; b < 4; ++b)
                            bytes[at + b] = static_cast<char>((v >> (8 * b)) & 0xff);
                    }
                } else {
                    PutU64(bytes, at, v);
                }
                return "header field at " + std::to_string(at) + " -> " + std::to_string(v);
            }
            case 2: {  // real_bytes or endianness
                if (bytes.size() < HeaderBytes) return "no header";
                const std::size_t at = Pick(rng, 2) == 0 ? OffsetRealBytes : OffsetEndianness;
                static constexpr std::array<int, 6> Values = {0, 1, 2, 4, 8, 255};
                const int v = Values[Pick(rng, Values.size())];
                bytes[at] = static_cast<char>(v);
                return "header byte " + std::to_string(at) + " -> " + std::to_string(v);
            }
            case 3:
            case 4: {  // a word of the payload (a length, a count, a value) to an extreme
                if (bytes.size() < HeaderBytes + 8 + ChecksumBytes) return "no payload";
                const std::size_t span = bytes.size() - HeaderBytes - ChecksumBytes - 8;
                const std::size_t at = HeaderBytes + Pick(rng, span + 1);
                const std::uint64_t v = ExtremeWords[Pick(rng, ExtremeWords.size())];
                PutU64(bytes, at, v);
                return "payload word at " + std::to_string(at) + " -> " + std::to_string(v);
            }
            case 5: {  // truncate, or append
                if (Pick(rng, 2) == 0) {
                    const std::size_t size = Pick(rng, bytes.size() + 1);
                    bytes.resize(size);
                    return "truncate to " + std::to_string(size) + " bytes";
                }
                const std::size_t n = 1 + Pick(rng, 4096);
                bytes.insert(bytes.size() - std::min<std::size_t>(bytes.size(), ChecksumBytes),
                             std::string(n, static_cast<char>(Pick(rng, 256))));
                return "insert " + std::to_string(n) + " bytes before the trailer";
            }
            case 6: {  // zero or 0xff a stretch
                if (bytes.empty()) return "nothing to overwrite";
                const std::size_t at = Pick(rng, bytes.size());
                const std::size_t n = std::min(bytes.size() - at, 1 + Pick(rng, 256));
                const char fill = Pick(rng, 2) == 0 ? '\0' : '\xff';
                std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                          bytes.begin() + static_cast<std::ptrdiff_t>(at + n), fill);
                return "fill " + std::to_string(n) + " bytes at " + std::to_string(at);
            }
            default: {  // the case inside, mutated as a case file
                const auto [at, length] = CaseText(bytes);
                if (length == 0) return "no case text";
                const CaseMutator cases({{"checkpoint case", bytes.substr(at + 8, length)}}, keys_);
                const Mutant m = cases.Make(seed ^ 0x5eed, index * 16 + Pick(rng, 16));
                bytes.replace(at + 8, length, m.text);
                PutU64(bytes, at, m.text.size());
                return "case text: " + m.description;
            }
        }
    }

    std::string base_;
    std::vector<KeyDoc> keys_;
};

/// Whether a refusal's first error line names the file.
inline bool NamesFile(const std::string& output, const std::string& path) {
    return ErrorLine(output).find(path) != std::string::npos;
}

/// The checkpoint fuzzer: jobs [first, first + count) of seed; job j tries mutant j / 3 with
/// `nigori inspect MUTANT` (j % 3 == 0), `nigori branch MUTANT -o OUT --until T` (1), or
/// `nigori resume OUT --until T` (2) where OUT is a copy of baseRun whose newest checkpoint
/// (newestName) is the mutant, with the older ones kept to fall back on.
inline FuzzSummary RunCheckpointFuzz(const CheckpointMutator& mutator, std::uint64_t seed,
                                     std::uint64_t first, std::uint64_t count, int parallel,
                                     const std::string& nigori, const std::string& until,
                                     const fs::path& baseRun, const std::string& newestName,
                                     const fs::path& workDir, const fs::path& keepDir,
                                     const RunLimits& limits = {},
                                     std::ostream* journal = nullptr) {
    static constexpr std::array<const char*, 3> Commands = {"inspect", "branch", "resume"};
    const auto makeJob = [&](std::uint64_t job) {
        Mutant m = mutator.Make(seed, job / 3);
        FuzzJob j;
        j.bytes = std::move(m.text);
        j.extension = ".ckpt";
        const std::size_t command = job % 3;
        j.description = std::string(Commands[command]) + " of mutant " + std::to_string(job / 3) +
                        ": " + m.description;
        j.args = [&, command](const fs::path& mutant, const fs::path& out) {
            if (command == 0) return std::vector<std::string>{nigori, "inspect", mutant.string()};
            if (command == 1) {
                return std::vector<std::string>{
                    nigori, "branch",      mutant.string(), "-o", out.string(), "--until",
                    until,  "--max-steps", limits.maxSteps, "-q", "--threads",  "1"};
            }
            std::error_code ec;
            fs::copy(baseRun, out, fs::copy_options::recursive, ec);
            fs::copy_file(mutant, out / "checkpoints" / newestName,
                          fs::copy_options::overwrite_existing, ec);
            return std::vector<std::string>{
                nigori,        "resume",        out.string(), "--until",   until,
                "--max-steps", limits.maxSteps, "-q",         "--threads", "1"};
        };
        j.located = [command, &newestName](const std::string& output, const fs::path& mutant,
                                           const fs::path& out) {
            return NamesFile(output, command == 2 ? (out / "checkpoints" / newestName).string()
                                                  : mutant.string());
        };
        return j;
    };
    return RunFuzz(makeJob, first, count, parallel, workDir, keepDir,
                   "checkpoint_seed" + std::to_string(seed) + "_job", limits, journal);
}

}  // namespace nigori::fuzz
