#pragma once
/// The OpenMP thread count of a run: a limit that keeps libgomp from running out of
/// resources (issue 15 item 9: --threads 100000 or OMP_NUM_THREADS=100000 crashed in libgomp).
#include <fmt/format.h>
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>

namespace nigori {

/// The most threads a run may ask for: four per core (more only adds waiting), at least 8.
inline int ThreadLimit() { return std::max(8, 4 * std::max(1, omp_get_num_procs())); }

/// "" if n threads (0: the default) may be used, else the message saying why not.
inline std::string CheckThreadCount(long long n) {
    if (n < 0) return fmt::format("{} threads: give 0 (the default) or a positive count", n);
    if (n > ThreadLimit()) {
        return fmt::format("{} threads is more than {} (four per core; this machine has {} cores)",
                           n, ThreadLimit(), omp_get_num_procs());
    }
    return "";
}

/// CLI11 check of a --threads N option (CheckThreadCount).
inline CLI::Validator ThreadCountCheck() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            std::size_t used = 0;
            long long n = 0;
            try {
                n = std::stoll(text, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == 0 || used != text.size())
                return "expected a thread count (0: the default), got '" + text + "'";
            return CheckThreadCount(n);
        },
        "N");
}

/// If OMP_NUM_THREADS (or anything before) asked for more than ThreadLimit(), fall back to one
/// thread per core; returns the warning to print, or "".
inline std::string ClampDefaultThreads() {
    const int asked = omp_get_max_threads();
    if (asked <= ThreadLimit()) return "";
    omp_set_num_threads(omp_get_num_procs());
    return fmt::format(
        "OpenMP was asked for {} threads (OMP_NUM_THREADS?), more than {} (four per core): "
        "using {}, one per core",
        asked, ThreadLimit(), omp_get_num_procs());
}

}  // namespace nigori
