#pragma once
/// Stabilisation after the projection (isph.md §14 step 10): dynamic stabilisation (DS,
/// §10.2), Fickian particle shifting (Lind et al. 2012) and the last-resort wall and domain
/// guards. Owns its scratch; writes only particle i's own entries.
#include <cstdint>
#include <functional>
#include <vector>

#include "neighbours.h"
#include "stage_context.h"

namespace nigori {

/// mark[i] = 1 for fluid particles flagged free-surface (p.surface) or within `rings`
/// kernel supports of one (ring by ring over the neighbour lists of ctx.grid at p.x); next is
/// scratch of the same size.
void NearSurface(const StageContext& ctx, const ParticleArrays& p, int rings,
                 std::vector<std::uint8_t>& mark, std::vector<std::uint8_t>& next);

/// The parts of Stabilisation::Apply, in their order.
enum class StabilisationPart { Ds, Shifting, WallGuard };

class Stabilisation {
  public:
    /// DS (scheme.ds), shifting (scheme.shifting), then the guards. xPre (m) are the
    /// pre-correction positions r* along which DS pushes close pairs apart. after, if given,
    /// is called after each part that ran (the energy budget measures each one).
    void Apply(const StageContext& ctx, const DomainBox& domain, const std::vector<Vec2>& xPre,
               ParticleArrays& p, Real dt,
               const std::function<void(StabilisationPart)>& after = nullptr);

    /// Dynamic stabilisation (isph.md §10.2): pairs closer than d_DS are pushed apart along
    /// the direction of their pre-correction positions, du_i = C_DS dt / (2 tau^2) sum_j
    /// -delta e (tau = FeedbackTimeScale of scheme.ds_time: dt for Tsuruta's form);
    /// with ds_zone = free_surface only within two kernel supports of the free surface, with
    /// boundaries (the default) there and within one kernel support of a wall.
    void Stabilise(const StageContext& ctx, const std::vector<Vec2>& xPre, ParticleArrays& p,
                   Real dt);
    /// Fickian shifting dr_i = -D grad C_i, D = A h U dt (U: scheme.shifting_speed), |dr| <=
    /// shifting_max d0, only tangential near the free surface and at sharp density interfaces; u_i
    /// += (dr . grad) u_i (GC gradient; scheme.shifting_velocity), C likewise with the sediment
    /// total kept.
    void Shift(const StageContext& ctx, ParticleArrays& p, Real dt);
    /// A fluid particle that crossed a wall surface (or an inlet's segment, into its buffer) is
    /// put back d0/4 in front of it with its wall-normal velocity removed; one that left the
    /// domain or passed an outlet ([[outlet]]) is retired.
    static void GuardWalls(const StageContext& ctx, const DomainBox& domain, ParticleArrays& p);

  private:
    static void KeepSedimentTotal(const ParticleArrays& p, std::vector<Real>& dc);

    std::vector<Vec2> du;                      ///< m/s, velocity change (DS, shifting)
    std::vector<Vec2> gradShift, gradC, dr;    ///< shifting: tensile and plain grad C, 1/m; m
    std::vector<Vec2> gradUx, gradUy;          ///< shifting: GC gradients of u_x, u_y, 1/s
    std::vector<Vec2> gradRho;                 ///< shifting: plain grad rho, kg/m^4
    std::vector<std::uint8_t> wallNear;        ///< shifting: a wall particle within r_e
    std::vector<Real> dc;                      ///< 1, shifting's correction of C
    std::vector<std::vector<Real>> dcClass;    ///< 1, the same per grain-size class
    std::vector<std::uint8_t> zone, zoneNext;  ///< near-surface marks
};

}  // namespace nigori
