// Stiffness probe of the two-layer tank (docs/research/b8-lock-exchange, ninth stop): the
// mass-weighted coupling m_i da_i/dx_j of two particles, by finite differences over one step
// from the lattice, against m_j da_j/dx_i. Build against the core library (one command):
//   g++ -O2 -std=c++20 -I. -I/usr/include/eigen3 -o /tmp/stiff
//       docs/research/b8-lock-exchange/stiffness_probe.cpp
//       -Lbuild/release/core -lnigori_core -fopenmp -lmuparser
//   OMP_NUM_THREADS=1 /tmp/stiff RHO_HEAVY DT     (e.g. 1300 1e-4)
#include <cstdio>
#include <cstdlib>

#include "core/simulation.h"
#include "tests/support/test_cases.h"
using namespace nigori;
static Real heavyRho = 1300;
static std::size_t Find(const ParticleArrays& p, Real x, Real y) {
    std::size_t k = 0;
    Real best = 1e9;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid) {
            const Real d = std::abs(p.x[i].x() - x) + std::abs(p.x[i].y() - y);
            if (d < best) {
                best = d, k = i;
            }
        }
    return k;
}
// a of particle at (xi, yi) after one step when the particle at (xj, yj) is moved by e along dir.
static Vec2 Acc(Real xi, Real yi, Real xj, Real yj, int dir, Real e, Real dt, Real* mass) {
    SimulationSettings s = testing::Hydrostatic(0.01, 0.5);
    s.fluidBlocks = {{"heavy", Vec2(0, 0), Vec2(0.5, 0.25), heavyRho},
                     {"light", Vec2(0, 0.25), Vec2(0.5, 0.5), 1000.0}};
    s.time.maxDt = dt;
    if (std::getenv("NOSHIFT")) s.scheme.shifting = false;                 // shifting off
    if (std::getenv("MEANRHO")) s.scheme.pairDensity = PairDensity::Mean;  // the mean pair rho
    s.time.minDt = dt * 1e-3;
    Simulation sim(s);
    auto& p = sim.Particles();
    const std::size_t i = Find(p, xi, yi), j = Find(p, xj, yj);
    const int id = p.id[i];
    if (dir >= 0) p.x[j][dir] += e;
    sim.Step();
    auto& q = sim.Particles();
    for (std::size_t k = 0; k < q.Size(); ++k)
        if (q.id[k] == id) {
            if (mass) *mass = q.rho[k];
            return q.u[k] / sim.Time();
        }
    return Vec2::Zero();
}
int main(int argc, char** argv) {
    heavyRho = std::atof(argv[1]);
    const Real dt = std::atof(argv[2]), e = 1e-6;
    const Real pairs[][4] = {
        {0.255, 0.245, 0.255, 0.255},   // heavy top row / light bottom row, vertical
        {0.255, 0.245, 0.265, 0.255},   // diagonal across the jump
        {0.255, 0.355, 0.255, 0.365},   // light-light vertical
        {0.255, 0.355, 0.265, 0.365},   // light-light diagonal
        {0.255, 0.145, 0.265, 0.155}};  // heavy-heavy diagonal
    for (auto& pr : pairs) {
        Real mi = 0, mj = 0;
        const Vec2 ai0 = Acc(pr[0], pr[1], pr[2], pr[3], -1, e, dt, &mi);
        const Vec2 aj0 = Acc(pr[2], pr[3], pr[0], pr[1], -1, e, dt, &mj);
        Mat2 Kij, Kji;
        for (int b = 0; b < 2; ++b) {
            Kij.col(b) = mi * (Acc(pr[0], pr[1], pr[2], pr[3], b, e, dt, nullptr) - ai0) / e;
            Kji.col(b) = mj * (Acc(pr[2], pr[3], pr[0], pr[1], b, e, dt, nullptr) - aj0) / e;
        }
        const Mat2 sym = (Kij + Kji.transpose()) / 2, anti = (Kij - Kji.transpose()) / 2;
        std::printf(
            "pair (%.3f,%.3f)-(%.3f,%.3f) rho %.0f/%.0f: |K_ij| %.3e |K_ji| %.3e |sym| %.3e |anti| "
            "%.3e (%.1f %%)\n",
            pr[0], pr[1], pr[2], pr[3], mi, mj, Kij.norm(), Kji.norm(), sym.norm(), anti.norm(),
            100 * anti.norm() / sym.norm());
        std::printf("   K_ij = [%+.3e %+.3e; %+.3e %+.3e]  K_ji^T = [%+.3e %+.3e; %+.3e %+.3e]\n",
                    Kij(0, 0), Kij(0, 1), Kij(1, 0), Kij(1, 1), Kji(0, 0), Kji(1, 0), Kji(0, 1),
                    Kji(1, 1));
    }
}
