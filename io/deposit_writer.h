#pragma once
/// OUT/deposit.csv: the deposit along the bed, one block of rows per output time.
#include <cstdio>
#include <string>
#include <vector>

#include "core/simulation.h"

namespace nigori {

/// The wall particles sediment can reach (their wall faces up or sideways, normal . (-g) >
/// -0.5 |g|), in order of x (then y): the rows of deposit.csv, and the deposit profile of
/// nigori serve.
std::vector<std::size_t> BedParticles(const ParticleArrays& p, const Vec2& gravity);

/// Writes `time,x,y,mass_per_area` rows: for every wall particle that sediment can reach (its
/// wall faces up or sideways, normal . (-g) > -0.5 |g|; side walls collect a little next to
/// the corners), in order of x, the deposited sediment as mass per bed area rho_s V_dep / A_b
/// (kg/m^2, A_b = d0 per metre width; no porosity needed). So the rows of one time integrate
/// to deposited_volume. The file is
/// flushed after every block, so it is complete while the run goes on.
class DepositWriter {
  public:
    /// Creates (truncates) the file, or with append keeps the rows with time <= keepUpTo (s)
    /// of an existing file and appends after them (a resumed run); throws
    /// std::runtime_error if it cannot.
    /// binWidth (m) > 0 sums the wall particles into bins [k w, (k + 1) w) of x instead: one
    /// row per bin that holds a bed particle, at the bin centre, y the mean of its particles,
    /// mass_per_area = rho_s sum V_dep / w (kg per m^2 of horizontal bed).
    /// With grain-size classes (classNames, two or more) every row also has
    /// mass_per_area_<class> for each class and d50 (m), the median grain size of the row's
    /// deposit by mass (nan where there is none).
    explicit DepositWriter(std::string path, bool append = false, double keepUpTo = 0,
                           Real binWidth = 0, const std::vector<std::string>& classNames = {});
    ~DepositWriter();
    DepositWriter(const DepositWriter&) = delete;
    DepositWriter& operator=(const DepositWriter&) = delete;

    void Write(const Simulation& sim);
    const std::string& Path() const { return path; }

  private:
    /// The rows of a run with grain-size classes (bed: the bed particles in x order).
    void WriteClasses(const Simulation& sim, const std::vector<std::size_t>& bed);

    std::string path;
    std::FILE* file = nullptr;
    Real binWidth = 0;
    std::size_t classes = 0;
};

}  // namespace nigori
