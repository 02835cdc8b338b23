#!/usr/bin/python3
"""ns2d.py -- minimal 2D Boussinesq Navier-Stokes solver (MAC grid) for a
full-depth lock-release gravity current in a closed rectangular box.

Equations (Boussinesq, density difference carried by scalar s in [0,1]):
    du/dt + div(u u) = -grad p + nu lap u - g' s e_y
    ds/dt + div(u s) = kappa lap s
    div u = 0

Discretisation
  * staggered (MAC) grid: p, s at cell centres, u on x-faces, v on y-faces
  * advection of s, u, v in conservative (flux) form, face values from a
    MUSCL reconstruction with the van Leer limiter (2nd order in smooth
    regions, TVD).  The advecting face velocities of the u- and v-cells are
    averages of the MAC velocities, so they are discretely divergence free
    and the scalar is conserved to round-off.
  * 2nd-order central viscous/diffusive terms
  * time: 3-stage SSP Runge-Kutta (Shu-Osher), projection after every stage
  * pressure Poisson equation with homogeneous Neumann conditions on a
    uniform grid, solved exactly with DCT-II (scipy.fft.dctn)
  * time step from CFL (advective), viscous and buoyancy limits

Boundary conditions: no-penetration on all four walls (closed box, rigid lid
at y=H).  Tangential: free slip everywhere by default; --noslip-bottom makes
the bottom wall (y=0) no-slip (lid and end walls remain free slip).

Front x_f: largest x at which the scalar averaged over the bottom `nbot`
cells exceeds 0.5 (linear interpolation between cell centres).
Light (upper) front x_l: smallest x at which the scalar averaged over the top
`nbot` cells is below 0.5.
"""
import os
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import argparse
import json
import time
import numpy as np
from scipy.fft import dctn, idctn


def vanleer(a, b):
    ab = a * b
    return np.where(ab > 0.0, 2.0 * ab / np.where(ab > 0.0, a + b, 1.0), 0.0)


def muscl_faces(qp, vel, axis):
    """qp: quantity padded with one ghost on each side along `axis`
    (N real cells -> N+2).  vel: advecting velocity at the N-1 interior faces
    between consecutive real cells.  Returns upwind-biased MUSCL face values."""
    qp = np.moveaxis(qp, axis, 0)
    vel = np.moveaxis(vel, axis, 0)
    d = qp[1:] - qp[:-1]                 # N+1 differences
    slope = vanleer(d[:-1], d[1:])       # N slopes (real cells)
    q = qp[1:-1]
    qL = q[:-1] + 0.5 * slope[:-1]       # from left cell of each interior face
    qR = q[1:] - 0.5 * slope[1:]
    f = np.where(vel >= 0.0, qL, qR)
    return np.moveaxis(f, 0, axis)


class Solver:
    def __init__(self, nx, ny, Lx=2.0, Ly=0.2, x0=0.2, gp=0.0981, nu=1e-5,
                 kappa=1e-5, noslip_bottom=False, cfl=0.3, nbot=2):
        self.nx, self.ny, self.Lx, self.Ly = nx, ny, Lx, Ly
        self.dx, self.dy = Lx / nx, Ly / ny
        self.gp, self.nu, self.kappa = gp, nu, kappa
        self.noslip_bottom = noslip_bottom
        self.cfl = cfl
        self.nbot = nbot
        self.xc = (np.arange(nx) + 0.5) * self.dx
        self.yc = (np.arange(ny) + 0.5) * self.dy
        self.u = np.zeros((nx + 1, ny))
        self.v = np.zeros((nx, ny + 1))
        self.s = np.where(self.xc[:, None] < x0, 1.0, 0.0) * np.ones((1, ny))
        # eigenvalues of the Neumann 5-point Laplacian (DCT-II basis)
        kx = np.arange(nx)
        ky = np.arange(ny)
        lx = (2.0 * np.cos(np.pi * kx / nx) - 2.0) / self.dx**2
        ly = (2.0 * np.cos(np.pi * ky / ny) - 2.0) / self.dy**2
        lam = lx[:, None] + ly[None, :]
        lam[0, 0] = 1.0
        self.ilam = 1.0 / lam
        self.ilam[0, 0] = 0.0
        self.t = 0.0
        self.maxdiv = 0.0

    # ---------------- ghost padding ----------------
    def pad_u_y(self, u):
        """u (nx+1, ny) padded in y: free slip -> mirror, no slip -> negate."""
        lo = -u[:, :1] if self.noslip_bottom else u[:, :1]
        hi = u[:, -1:]
        return np.concatenate([lo, u, hi], axis=1)

    @staticmethod
    def pad_u_x(u):
        """u nodes 0..nx along x, normal component -> antisymmetric ghost."""
        return np.concatenate([-u[1:2], u, -u[-2:-1]], axis=0)

    @staticmethod
    def pad_v_x(v):
        """v (nx, ny+1) padded in x: end walls free slip -> mirror."""
        return np.concatenate([v[:1], v, v[-1:]], axis=0)

    @staticmethod
    def pad_v_y(v):
        return np.concatenate([-v[:, 1:2], v, -v[:, -2:-1]], axis=1)

    # ---------------- right-hand sides ----------------
    def rhs(self, u, v, s):
        nx, ny, dx, dy = self.nx, self.ny, self.dx, self.dy
        # ---- scalar ----
        Fx = np.zeros((nx + 1, ny))
        sp = np.concatenate([s[:1], s, s[-1:]], axis=0)
        Fx[1:-1] = u[1:-1] * muscl_faces(sp, u[1:-1], 0)
        Fy = np.zeros((nx, ny + 1))
        sp = np.concatenate([s[:, :1], s, s[:, -1:]], axis=1)
        Fy[:, 1:-1] = v[:, 1:-1] * muscl_faces(sp, v[:, 1:-1], 1)
        # diffusive fluxes (zero at walls)
        Fx[1:-1] -= self.kappa * (s[1:] - s[:-1]) / dx
        Fy[:, 1:-1] -= self.kappa * (s[:, 1:] - s[:, :-1]) / dy
        ds = -(Fx[1:] - Fx[:-1]) / dx - (Fy[:, 1:] - Fy[:, :-1]) / dy

        # ---- u momentum (interior nodes i=1..nx-1) ----
        uc = 0.5 * (u[1:] + u[:-1])                      # (nx, ny) centres
        Gx = uc * muscl_faces(self.pad_u_x(u), uc, 0)    # flux of u at centres
        vcor = 0.5 * (v[1:] + v[:-1])                    # (nx-1, ny+1) corners
        Gy = np.zeros((nx - 1, ny + 1))
        upy = self.pad_u_y(u[1:-1])
        Gy[:, 1:-1] = vcor[:, 1:-1] * muscl_faces(upy, vcor[:, 1:-1], 1)
        du = np.zeros_like(u)
        du[1:-1] = -(Gx[1:] - Gx[:-1]) / dx - (Gy[:, 1:] - Gy[:, :-1]) / dy
        # viscous
        ui = u[1:-1]
        lap = (u[2:] - 2 * ui + u[:-2]) / dx**2
        up = upy
        lap += (up[:, 2:] - 2 * ui + up[:, :-2]) / dy**2
        du[1:-1] += self.nu * lap

        # ---- v momentum (interior nodes j=1..ny-1) ----
        vc = 0.5 * (v[:, 1:] + v[:, :-1])                # (nx, ny) centres
        Hy = vc * muscl_faces(self.pad_v_y(v), vc, 1)
        ucor = 0.5 * (u[:, 1:] + u[:, :-1])              # (nx+1, ny-1) corners
        Hx = np.zeros((nx + 1, ny - 1))
        vpx = self.pad_v_x(v[:, 1:-1])
        Hx[1:-1] = ucor[1:-1] * muscl_faces(vpx, ucor[1:-1], 0)
        dv = np.zeros_like(v)
        dv[:, 1:-1] = -(Hy[:, 1:] - Hy[:, :-1]) / dy - (Hx[1:] - Hx[:-1]) / dx
        vi = v[:, 1:-1]
        lap = (v[:, 2:] - 2 * vi + v[:, :-2]) / dy**2
        lap += (vpx[2:] - 2 * vi + vpx[:-2]) / dx**2
        dv[:, 1:-1] += self.nu * lap
        # buoyancy
        dv[:, 1:-1] -= self.gp * 0.5 * (s[:, 1:] + s[:, :-1])
        return du, dv, ds

    def divergence(self, u, v):
        return (u[1:] - u[:-1]) / self.dx + (v[:, 1:] - v[:, :-1]) / self.dy

    def project(self, u, v):
        div = self.divergence(u, v)
        phi = idctn(dctn(div, type=2, norm="ortho") * self.ilam, type=2,
                    norm="ortho")
        u[1:-1] -= (phi[1:] - phi[:-1]) / self.dx
        v[:, 1:-1] -= (phi[:, 1:] - phi[:, :-1]) / self.dy
        d = np.abs(self.divergence(u, v)).max()
        self.maxdiv = max(self.maxdiv, d)
        return u, v

    def dt_limit(self):
        a = (np.abs(self.u).max() / self.dx + np.abs(self.v).max() / self.dy)
        dt_adv = self.cfl / max(a, 1e-12)
        h = min(self.dx, self.dy)
        dt_ref = self.cfl * h / np.sqrt(self.gp * self.Ly)   # start-up cap
        dt_visc = 0.2 * h**2 / max(self.nu, self.kappa)
        dt_buoy = self.cfl * np.sqrt(h / self.gp)
        return min(dt_adv, dt_ref, dt_visc, dt_buoy)

    def step(self, dt):
        u0, v0, s0 = self.u, self.v, self.s
        du, dv, ds = self.rhs(u0, v0, s0)
        u1, v1 = self.project(u0 + dt * du, v0 + dt * dv)
        s1 = s0 + dt * ds
        du, dv, ds = self.rhs(u1, v1, s1)
        u2, v2 = self.project(0.75 * u0 + 0.25 * (u1 + dt * du),
                              0.75 * v0 + 0.25 * (v1 + dt * dv))
        s2 = 0.75 * s0 + 0.25 * (s1 + dt * ds)
        du, dv, ds = self.rhs(u2, v2, s2)
        self.u, self.v = self.project(u0 / 3 + 2 / 3 * (u2 + dt * du),
                                      v0 / 3 + 2 / 3 * (v2 + dt * dv))
        self.s = s0 / 3 + 2 / 3 * (s2 + dt * ds)
        self.t += dt

    # ---------------- diagnostics ----------------
    def front(self, nb=None):
        nb = self.nbot if nb is None else nb
        prof = self.s[:, :nb].mean(axis=1)
        return self._last_above(prof)

    def light_front(self, nb=None):
        nb = self.nbot if nb is None else nb
        prof = self.s[:, -nb:].mean(axis=1)
        # smallest x where prof < 0.5
        below = np.nonzero(prof < 0.5)[0]
        if len(below) == 0:
            return self.Lx
        i = below[0]
        if i == 0:
            return 0.0
        a, b = prof[i - 1], prof[i]
        return self.xc[i - 1] + (a - 0.5) / (a - b) * self.dx

    def _last_above(self, prof):
        above = np.nonzero(prof > 0.5)[0]
        if len(above) == 0:
            return 0.0
        i = above[-1]
        if i == self.nx - 1:
            return self.Lx
        a, b = prof[i], prof[i + 1]
        return self.xc[i] + (a - 0.5) / (a - b) * self.dx


def fit_window(t, x, lo, hi):
    m = (x >= lo) & (x <= hi)
    if m.sum() < 5 or x.max() < hi - 0.02:
        return None
    A = np.vstack([t[m], np.ones(m.sum())]).T
    (U, c), *_ = np.linalg.lstsq(A, x[m], rcond=None)
    return U


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nx", type=int, default=400)
    ap.add_argument("--ny", type=int, default=40)
    ap.add_argument("--nu", type=float, default=1e-5)
    ap.add_argument("--kappa", type=float, default=None,
                    help="scalar diffusivity (default = nu)")
    ap.add_argument("--gp", type=float, default=0.0981, help="reduced gravity g'")
    ap.add_argument("--x0", type=float, default=0.2, help="lock length")
    ap.add_argument("--Lx", type=float, default=2.0)
    ap.add_argument("--H", type=float, default=0.2)
    ap.add_argument("--noslip-bottom", action="store_true")
    ap.add_argument("--cfl", type=float, default=0.3)
    ap.add_argument("--tend", type=float, default=20.0)
    ap.add_argument("--xstop", type=float, default=1.6,
                    help="stop when x_f exceeds this")
    ap.add_argument("--nbot", type=int, default=2,
                    help="bottom cells averaged for the front")
    ap.add_argument("--out", default="run", help="output prefix")
    ap.add_argument("--snap", type=float, default=0.0,
                    help="save scalar field every SNAP s (0: none)")
    a = ap.parse_args()
    kappa = a.nu if a.kappa is None else a.kappa
    S = Solver(a.nx, a.ny, Lx=a.Lx, Ly=a.H, x0=a.x0, gp=a.gp, nu=a.nu,
               kappa=kappa, noslip_bottom=a.noslip_bottom, cfl=a.cfl,
               nbot=a.nbot)
    mass0 = S.s.sum()
    rec = [(0.0, S.front(), S.front(1), S.light_front(), S.light_front(1))]
    snaps = {}
    nsnap = 1
    wall0 = time.time()
    nstep = 0
    next_print = 1.0
    while S.t < a.tend - 1e-12:
        dt = min(S.dt_limit(), a.tend - S.t)
        S.step(dt)
        nstep += 1
        rec.append((S.t, S.front(), S.front(1), S.light_front(),
                    S.light_front(1)))
        if a.snap > 0 and S.t >= nsnap * a.snap - 1e-9:
            snaps["s_%05.2f" % S.t] = S.s.astype(np.float32)
            nsnap += 1
        if not np.isfinite(S.u).all():
            print("BLOW-UP at t=%.3f" % S.t, flush=True)
            break
        if S.t >= next_print:
            # KE and buoyant PE in J/m for rho0 = 1000 kg/m^3 (to compare with nigori's
            # energy.csv: kinetic_energy, buoyant_potential_energy)
            ke = 0.5 * 1000 * ((S.u**2).sum() + (S.v**2).sum()) * S.dx * S.dy
            peb = 1000 * S.gp * (S.s * S.yc[None, :]).sum() * S.dx * S.dy
            print("t=%6.2f dt=%.2e xf=%.4f xl=%.4f maxdiv=%.1e mass_err=%.1e "
                  "smin=%.2e smax=%.4f KE=%.5f PEb=%.5f wall=%.0fs" %
                  (S.t, dt, rec[-1][1], rec[-1][3], S.maxdiv,
                   S.s.sum() / mass0 - 1, S.s.min(), S.s.max(), ke, peb,
                   time.time() - wall0), flush=True)
            next_print += 1.0
        if rec[-1][1] > a.xstop:
            break
    wall = time.time() - wall0
    R = np.array(rec)
    np.savetxt(a.out + "_front.txt", R,
               header="t xf(nbot) xf(1cell) xl(ntop) xl(1cell)")
    if snaps:
        np.savez_compressed(a.out + "_snaps.npz", **snaps)
    t, xf = R[:, 0], R[:, 1]
    res = dict(nx=a.nx, ny=a.ny, nu=a.nu, kappa=kappa,
               noslip_bottom=a.noslip_bottom, steps=nstep, wall_s=wall,
               t_end=S.t, xf_end=float(xf[-1]),
               mass_rel_err=float(S.s.sum() / mass0 - 1),
               max_div_after_projection=float(S.maxdiv),
               smin=float(S.s.min()), smax=float(S.s.max()))
    sq = np.sqrt(a.gp * a.H)
    for name, (lo, hi) in dict(a=(0.25, 0.45), b=(0.5, 1.2),
                               c=(1.2, 1.6)).items():
        U = fit_window(t, xf, lo, hi)
        res["U_" + name] = U
        res["Fr_" + name] = None if U is None else U / sq
    print(json.dumps(res, indent=1))
    with open(a.out + "_summary.json", "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
