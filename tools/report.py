"""nigori report: figures and a summary of one or more runs (e.g. the McLeod study).

Run by `nigori report RUN... -o DIR` (which passes --nigori, the path of its own binary, used
to draw the concentration panels), or directly with /usr/bin/python3 (Debian's
python3-matplotlib; `tools/install-deps --python`).

Reads per run: front.csv, deposit.csv, diagnostics.csv, case.resolved.toml, lineage.toml.
Writes into DIR: front.png, deposit.png, suspension.png (the share of the grains in
suspension against t_f), panels_<run>.png, report.md; with grain-size classes
also deposit_classes.png (the deposit of each class) and d50.png (the deposit's d50 along x).

The settings compared are the resolved ones: `nigori report` passes, per run, its
case.resolved.toml as this nigori resolves it (--resolved), so a key that an older run's file
lacks reads as its current default rather than as missing. Paths in report.md are relative to
DIR.
"""

import argparse
import csv
import math
import os
import subprocess
import sys
import tomllib

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:  # pragma: no cover - depends on the machine
    sys.exit(
        "error: matplotlib is missing for this Python ({}); install it with "
        "tools/install-deps --python (Debian: python3-matplotlib)".format(sys.executable)
    )

# Times after the front passed the reference point at which the report gives the front.
FRONT_TIMES = (5.0, 10.0, 20.0)
# The fronts have parted once they differ by more than this share of their mean position.
PARTING_SHARE = 0.05
# The head is lost once the front falls back below this share of its furthest position.
HEAD_LOST = 0.5


def read_csv(path):
    """Rows of a CSV as dicts of floats (empty cells are None); [] if the file is missing."""
    if not os.path.exists(path):
        return []
    rows = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            rows.append({k: (float(v) if v not in ("", None) else None) for k, v in row.items()})
    return rows


def interpolate(xs, ys, x):
    """Linear interpolation of ys(xs) at x; None outside [xs[0], xs[-1]]."""
    if not xs or x < xs[0] or x > xs[-1]:
        return None
    for k in range(1, len(xs)):
        if xs[k] >= x:
            a, b = xs[k - 1], xs[k]
            w = 0.0 if b == a else (x - a) / (b - a)
            return ys[k - 1] + w * (ys[k] - ys[k - 1])
    return ys[-1]


def flatten(table, prefix=""):
    """{"sediment.model": "model_2", ...} of a TOML table (arrays of tables by index)."""
    out = {}
    for key, value in table.items():
        path = prefix + key
        if isinstance(value, dict):
            out.update(flatten(value, path + "."))
        elif isinstance(value, list) and value and isinstance(value[0], dict):
            for i, item in enumerate(value):
                out.update(flatten(item, "{}[{}].".format(path, i)))
        else:
            out[path] = value
    return out


class Run:
    def __init__(self, path, resolved_by_nigori=None):
        """resolved_by_nigori: the run's settings as this nigori resolves them (a TOML file;
        None: the run's own case.resolved.toml as it stands)."""
        self.path = os.path.normpath(path)
        self.name = os.path.basename(self.path)
        resolved = os.path.join(self.path, "case.resolved.toml")
        if not os.path.exists(resolved):
            sys.exit(
                "error: {} is not a run directory (no case.resolved.toml); pass directories "
                "written by nigori run or nigori branch".format(path)
            )
        with open(resolved_by_nigori or resolved, "rb") as f:
            self.case = tomllib.load(f)
        self.settings = flatten(self.case)
        self.model = self.settings.get("sediment.model", "none")
        # "model_1", not "model_1 (model_1)", where the run is named after its model.
        self.label = self.name if self.name == self.model else "{} ({})".format(self.model, self.name)
        self.front = read_csv(os.path.join(self.path, "front.csv"))
        self.deposit = read_csv(os.path.join(self.path, "deposit.csv"))
        self.diagnostics = read_csv(os.path.join(self.path, "diagnostics.csv"))
        self.parent = None
        lineage = os.path.join(self.path, "lineage.toml")
        if os.path.exists(lineage):
            with open(lineage, "rb") as f:
                self.parent = tomllib.load(f).get("parent")
        passed = [r for r in self.front if r["t_f"] is not None]
        self.t_ref = passed[0]["time"] - passed[0]["t_f"] if passed else None
        # Rows without a front: no current any more (it has deposited or thinned out).
        with_front = [r for r in passed if r["x_front"] is not None]
        # The first row after the last front: where the front vanished altogether.
        after = [r["t_f"] for r in passed if with_front and r["t_f"] > with_front[-1]["t_f"]]
        passed = with_front
        self.tf = [r["t_f"] for r in passed]
        self.xf = [r["x_front"] for r in passed]
        # The head is lost where the front falls back to less than half of its furthest
        # distance from the reference point: the furthest turbid particle near the bed is then
        # what is left upslope, not the current's nose. The front ends there.
        self.head_lost = None
        self.fallback = None
        furthest = 0.0
        least = 10 * self.settings.get("particles.spacing", 0.0)  # past the start's jitter
        for k, (t, x) in enumerate(zip(self.tf, self.xf)):
            if furthest > least and x < HEAD_LOST * furthest:
                self.head_lost, self.fallback = t, x
                self.tf, self.xf = self.tf[:k], self.xf[:k]
                break
            furthest = max(furthest, x)
        # No turbid water near the bed left at all: the head is lost where the front vanished
        # (it did not fall back first; fallback stays None).
        if self.head_lost is None and after and furthest > least:
            self.head_lost = after[0]

    def front_at(self, tf):
        return interpolate(self.tf, self.xf, tf)

    def suspension(self):
        """(t_f, share) of the grains in suspension, suspended_volume over suspended +
        deposited at the first diagnostics row, from the front's reference time on."""
        rows = [r for r in self.diagnostics
                if r.get("suspended_volume") is not None and r.get("deposited_volume") is not None]
        if not rows or self.t_ref is None:
            return [], []
        total = rows[0]["suspended_volume"] + rows[0]["deposited_volume"]
        if total <= 0:
            return [], []
        rows = [r for r in rows if r["time"] >= self.t_ref - 1e-12]
        return ([r["time"] - self.t_ref for r in rows],
                [r["suspended_volume"] / total for r in rows])

    def final_deposit(self):
        """(time, xs, mass_per_area) of the last block of deposit.csv."""
        if not self.deposit:
            return None, [], []
        t = self.deposit[-1]["time"]
        rows = [r for r in self.deposit if r["time"] == t]
        return t, [r["x"] for r in rows], [r["mass_per_area"] for r in rows]

    def classes(self):
        """The grain-size classes of deposit.csv (its mass_per_area_<class> columns), in order."""
        if not self.deposit:
            return []
        return [k[len("mass_per_area_"):] for k in self.deposit[0] if k.startswith("mass_per_area_")]

    def final_deposit_of(self, column):
        """(xs, values) of a deposit.csv column in its last block."""
        if not self.deposit:
            return [], []
        t = self.deposit[-1]["time"]
        rows = [r for r in self.deposit if r["time"] == t]
        return [r["x"] for r in rows], [r[column] for r in rows]

    def released_mass(self):
        """kg/m of grains the case says were released ([slope_tank]), or None."""
        s = self.settings
        if "slope_tank.release_volume" not in s:
            return None
        rho_l = s.get("water.density", 1000.0)
        rho_s = s.get("sediment.rho_s", 2650.0)
        c0 = (s["slope_tank.release_density"] - rho_l) / (rho_s - rho_l)
        return s["slope_tank.release_volume"] * c0 * rho_s


def relative_to(path, out_dir):
    """path as seen from the report directory (a machine's absolute paths stay out of it)."""
    return os.path.relpath(os.path.abspath(path), os.path.abspath(out_dir))


def parent_checkpoint(r, out_dir):
    """The parent checkpoint of r relative to the report directory, or None for a root run.
    lineage.toml holds it as given to nigori branch; a relative one is found in the parent
    run's checkpoints/ (its absolute directory is in [parent] run)."""
    if not r.parent:
        return None
    ck = r.parent.get("checkpoint", "")
    if not os.path.isabs(ck):
        parent_run = r.parent.get("run", "")
        candidate = os.path.join(parent_run, "checkpoints", os.path.basename(ck))
        if parent_run and os.path.exists(candidate):
            ck = candidate
        elif not os.path.exists(ck):
            return ck  # where it was, as given; nothing on this machine to relate it to
    return relative_to(ck, out_dir)


def fmt(v, digits=3, unit=""):
    if v is None:
        return "—"
    return "{:.{}g}{}".format(v, digits, unit)


def save(path, write):
    """write(tmp) writes a file under a temporary name, renamed to path when it is whole. On an
    I/O error (a full disk) the temporary file is removed, path is left as it was, and the
    report stops with a message naming path."""
    tmp = path + ".tmp"
    try:
        write(tmp)
        os.replace(tmp, path)
    except OSError as e:
        try:
            os.remove(tmp)
        except OSError:
            pass
        sys.exit("error: cannot write {}: {}".format(path, e.strerror or e))


def plot(out, title, xlabel, ylabel, draw):
    """One figure: draw(ax) adds the lines; legend by settling model."""
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=150)
    draw(ax)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:  # a run without that output draws no line
        ax.legend(title="settling model")
    fig.tight_layout()
    save(out, lambda tmp: fig.savefig(tmp, format="png"))
    plt.close(fig)


def draw_front(runs, out):
    def draw(ax):
        for r in runs:
            if r.tf:
                ax.plot(r.tf, r.xf, label=r.label, lw=1.6)

    plot(out, "Density-current front", "t_f: time since the front passed the reference point [s]",
         "front position x_front [m]", draw)


def parting_time(a, b, share=PARTING_SHARE):
    """The first t_f from which the fronts of runs a and b differ by more than share of
    their mean distance from the reference point for the rest of the time both have a
    front; None if they never do."""
    tfs = [t for t in a.tf if b.tf and b.tf[0] <= t <= b.tf[-1]]
    apart = None
    for t in tfs:
        xa, xb = a.front_at(t), b.front_at(t)
        mean = 0.5 * (abs(xa) + abs(xb))
        if not (mean > 0 and abs(xb - xa) > share * mean):
            apart = None
        elif apart is None:
            apart = t
    return apart


def draw_suspension(runs, out):
    def draw(ax):
        for r in runs:
            tf, share = r.suspension()
            if tf:
                ax.plot(tf, [100 * v for v in share], label=r.label, lw=1.6)
        ax.set_ylim(bottom=0)

    plot(out, "Grains in suspension", "t_f: time since the front passed the reference point [s]",
         "share of the grains in suspension [%]", draw)


def draw_deposit(runs, out):
    def draw(ax):
        for r in runs:
            t, xs, ms = r.final_deposit()
            if xs:
                ax.step(xs, ms, where="mid", label="{} at t = {:.3g} s".format(r.label, t), lw=1.4)

    plot(out, "Deposit along the bed", "x from the initial shoreline [m]",
         "deposited mass per bed area [kg/m²]", draw)


def draw_classes(runs, out_classes, out_d50):
    """With grain-size classes: the deposit of each class along the bed, and its d50 along x.
    Returns whether any run has classes (else nothing is drawn)."""
    graded = [r for r in runs if r.classes()]
    if not graded:
        return False
    styles = ["-", "--", ":", "-."]

    def draw_mass(ax):
        for n, r in enumerate(graded):
            for k, c in enumerate(r.classes()):
                xs, ms = r.final_deposit_of("mass_per_area_" + c)
                ax.step(xs, ms, where="mid", ls=styles[k % len(styles)], lw=1.3,
                        color="C{}".format(n), label="{}: {}".format(r.label, c))

    plot(out_classes, "Deposit per grain-size class", "x from the initial shoreline [m]",
         "deposited mass per bed area [kg/m²]", draw_mass)

    def draw_d50(ax):
        for n, r in enumerate(graded):
            xs, ds = r.final_deposit_of("d50")
            _, ms = r.final_deposit_of("mass_per_area")
            # Where there is deposit to speak of (1e-3 of the peak): the numerical tails far
            # from the current hold 1e-100 kg/m^2 whose d50 means nothing.
            floor = 1e-3 * max(ms) if ms else 0
            pts = [(x, 1e6 * d) for x, d, m in zip(xs, ds, ms)
                   if d is not None and d == d and m > floor]
            if pts:
                ax.plot([p[0] for p in pts], [p[1] for p in pts], lw=1.4, color="C{}".format(n),
                        label=r.label)

    plot(out_d50, "Median grain size of the deposit (where it exceeds 1e-3 of its peak)",
         "x from the initial shoreline [m]", "d50 of the deposit [µm]", draw_d50)
    return True


def fining(r):
    """(d50 near, d50 far) in µm: the mass-weighted d50 of the first and last third of the
    deposit's extent along x (where the deposit exceeds 1 % of its peak), or None."""
    xs, ms = r.final_deposit_of("mass_per_area")
    _, ds = r.final_deposit_of("d50")
    if not ms or max(ms) <= 0:
        return None
    keep = [(x, m, d) for x, m, d in zip(xs, ms, ds) if m > 0.01 * max(ms) and d == d]
    if len(keep) < 3:
        return None
    lo, hi = keep[0][0], keep[-1][0]
    third = (hi - lo) / 3

    def mean(a, b):
        sel = [(m, d) for x, m, d in keep if a <= x <= b]
        w = sum(m for m, _ in sel)
        return 1e6 * sum(m * d for m, d in sel) / w if w > 0 else None

    return mean(lo, lo + third), mean(hi - third, hi)


def panel_times(r):
    """Times of the concentration panels: the front at the reference point and t_f = 5, 10,
    20 s where the run reached them, else four field times spread over the run."""
    end = r.diagnostics[-1]["time"] if r.diagnostics else None
    if r.t_ref is not None and end is not None:
        times = [r.t_ref + tf for tf in (0.0,) + FRONT_TIMES if r.t_ref + tf <= end + 1e-9]
        if len(times) >= 2:
            return times
    if end is None:
        return []
    start = r.diagnostics[0]["time"]
    return [start + k * (end - start) / 3 for k in range(4)]


def draw_panels(nigori, r, out):
    times = panel_times(r)
    if not times or not nigori:
        return None
    cmd = [nigori, "render", r.path, "-o", out, "--panels", ",".join("{:.6g}".format(t) for t in times), "-q"]
    s = r.settings
    if "slope_tank.slope_angle" in s:
        # The slope and the floor as far as the current went, not the whole tank; a colour
        # range that shows the dilute current (the release itself saturates).
        angle = math.radians(s["slope_tank.slope_angle"])
        length = s["slope_tank.slope_length_above_water"]
        x0 = -length * math.cos(angle) - 0.03
        runout = max(r.xf) if r.xf else 0.0
        x1 = min(s["slope_tank.tank_length"] + 0.03, max(1.5, runout + 0.5))
        y0 = -s["slope_tank.water_depth"] - 0.03
        y1 = length * math.sin(angle) + 0.12
        cmd += ["--view", "{:.4g},{:.4g},{:.4g},{:.4g}".format(x0, x1, y0, y1), "--range", "0,0.05"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0 and "cannot write {}".format(out) in res.stderr:
        # An I/O error writing the report (a full disk), not a run without panels to draw.
        sys.exit(res.stderr.strip())
    if res.returncode != 0:
        print("warning: panels of {} not drawn: {}".format(r.path, res.stderr.strip()), file=sys.stderr)
        return None
    return times


def differing_settings(runs):
    keys = sorted(set().union(*(r.settings.keys() for r in runs)))
    skip = ("output.", "name")
    diff = []
    for k in keys:
        if k.startswith(skip):
            continue
        values = [r.settings.get(k) for r in runs]
        if any(v != values[0] for v in values):
            diff.append((k, values))
    return diff


def write_report(runs, out_dir, panels):
    lines = ["# nigori report", ""]
    lines.append("Runs: " + ", ".join("`{}`".format(relative_to(r.path, out_dir)) for r in runs) + ".")
    lines.append("")
    lines.append("## Front position")
    lines.append("")
    lines.append("![front](front.png)")
    lines.append("")
    head = "| run | model | front passes x_ref at t [s] | " + " | ".join(
        "x_front at t_f = {:g} s [m]".format(t) for t in FRONT_TIMES) + " | run-out (furthest front) [m] |"
    lines.append(head)
    lines.append("|" + "---|" * (4 + len(FRONT_TIMES)))
    for r in runs:
        runout = max(r.xf) if r.xf else None
        cells = [r.name, r.model, fmt(r.t_ref, 4)] + [fmt(r.front_at(t), 3) for t in FRONT_TIMES] + [fmt(runout, 3)]
        lines.append("| " + " | ".join(cells) + " |")
    if len(runs) == 2 and runs[0].tf and runs[1].tf:
        lines.append("")
        parts = []
        for t in FRONT_TIMES:
            a, b = runs[0].front_at(t), runs[1].front_at(t)
            if a is not None and b is not None:
                parts.append("{:+.3f} m at t_f = {:g} s".format(b - a, t))
        if parts:
            lines.append("Front of {} minus front of {}: {}.".format(runs[1].label, runs[0].label, ", ".join(parts)))
        apart = parting_time(runs[0], runs[1])
        if lines[-1]:
            lines.append("")
        if apart is None:
            lines.append("The fronts do not part (they stay within {:.0%} of each other).".format(PARTING_SHARE))
        else:
            lines.append("The fronts part at t_f = {:.2f} s: from then on they differ by more than "
                         "{:.0%} of their mean position.".format(apart, PARTING_SHARE))
    lines.append("")
    lines.append("## Suspension")
    lines.append("")
    lines.append("![suspension](suspension.png)")
    lines.append("")
    lines.append("The share of the grains in suspension, and when the current's head is lost: the "
                 "front falls back below {:.0%} of its furthest position (the furthest turbid "
                 "particle near the bed is then what is left upslope; the front table and figure "
                 "end there).".format(HEAD_LOST))
    lines.append("")
    lines.append("| run | " + " | ".join("in suspension at t_f = {:g} s".format(t) for t in FRONT_TIMES)
                 + " | head lost at t_f [s] (the front then falls back to [m]) |")
    lines.append("|---|" + "---|" * (len(FRONT_TIMES) + 1))
    for r in runs:
        tf, share = r.suspension()
        cells = [r.name]
        for t in FRONT_TIMES:
            v = interpolate(tf, share, t) if tf else None
            cells.append("—" if v is None else "{:.1%}".format(v))
        if r.head_lost is None:
            cells.append("—")
        elif r.fallback is None:
            cells.append("{} (no front left)".format(fmt(r.head_lost, 3)))
        else:
            cells.append("{} ({})".format(fmt(r.head_lost, 3), fmt(r.fallback, 3)))
        lines.append("| " + " | ".join(cells) + " |")
    lines.append("")
    lines.append("## Deposit")
    lines.append("")
    lines.append("![deposit](deposit.png)")
    lines.append("")
    lines.append("| run | at t [s] | peak deposit [kg/m²] | at x [m] | deposit beyond the toe [kg/m] | deposit on the slope [kg/m] |")
    lines.append("|---|---|---|---|---|---|")
    for r in runs:
        t, xs, ms = r.final_deposit()
        peak = max(ms) if ms else None
        where = xs[ms.index(peak)] if ms else None
        last = r.diagnostics[-1] if r.diagnostics else {}
        lines.append("| {} | {} | {} | {} | {} | {} |".format(
            r.name, fmt(t, 4), fmt(peak, 3), fmt(where, 3), fmt(last.get("floor_deposit_mass"), 4),
            fmt(last.get("slope_deposit_mass"), 4)))
    graded = [r for r in runs if r.classes()]
    if graded:
        lines.append("")
        lines.append("## Grain sizes")
        lines.append("")
        lines.append("![deposit per class](deposit_classes.png)")
        lines.append("")
        lines.append("![d50 of the deposit](d50.png)")
        lines.append("")
        lines.append("| run | class | deposited [kg/m] | share of the deposit |")
        lines.append("|---|---|---|---|")
        for r in graded:
            xs, total = r.final_deposit_of("mass_per_area")
            width = (xs[1] - xs[0]) if len(xs) > 1 else 1.0
            all_mass = sum(total) * width
            for c in r.classes():
                _, ms = r.final_deposit_of("mass_per_area_" + c)
                m = sum(ms) * width
                lines.append("| {} | {} | {} | {} |".format(
                    r.name, c, fmt(m, 4), "—" if all_mass <= 0 else "{:.1%}".format(m / all_mass)))
        lines.append("")
        for r in graded:
            f = fining(r)
            if f and f[0] is not None and f[1] is not None:
                lines.append("{}: d50 of the deposit {:.0f} µm in its nearest third, {:.0f} µm in "
                             "its farthest: the deposit {} offshore.".format(
                                 r.label, f[0], f[1], "fines" if f[1] < f[0] else "does not fine"))
        lines.append("")
        lines.append("(Sums over the deposit.csv rows of the last time, times the row spacing.)")
    lines.append("")
    lines.append("## Sediment budget")
    lines.append("")
    lines.append("Suspended + deposited (bed and slope) + carried out of the domain, from diagnostics.csv.")
    lines.append("")
    lines.append("| run | released (case) [kg/m] | initial (particles) [kg/m] | at the end [kg/m] | end vs released | end vs initial |")
    lines.append("|---|---|---|---|---|---|")
    for r in runs:
        last = r.diagnostics[-1] if r.diagnostics else {}
        released = r.released_mass()
        initial = last.get("sediment_mass_initial")
        end = last.get("sediment_mass")
        rel = (end - released) / released if end is not None and released else None
        rel0 = (end - initial) / initial if end is not None and initial else None
        lines.append("| {} | {} | {} | {} | {} | {} |".format(
            r.name, fmt(released, 6), fmt(initial, 6), fmt(end, 6),
            "—" if rel is None else "{:+.2e}".format(rel),
            "—" if rel0 is None else "{:+.2e}".format(rel0)))
    lines.append("")
    lines.append("## Concentration")
    lines.append("")
    for r in runs:
        times = panels.get(r.name)
        if times:
            lines.append("### {}".format(r.label))
            lines.append("")
            lines.append("Times {} s{}; the colour bar stops at C = 0.05 so that the dilute "
                         "current shows (the release itself, C0 = 0.135, saturates).".format(
                             ", ".join("{:.3g}".format(t) for t in times),
                             " (t_f = 0, 5, 10, 20 s)" if r.t_ref is not None else ""))
            lines.append("")
            lines.append("![panels](panels_{}.png)".format(r.name))
            lines.append("")
    lines.append("## Settings")
    lines.append("")
    lines.append("| run | model | d50 [m] | spacing [m] | end [s] | parent |")
    lines.append("|---|---|---|---|---|---|")
    for r in runs:
        s = r.settings
        parent = "—"
        if r.parent:
            parent = "`{}` (t = {:.4g} s)".format(parent_checkpoint(r, out_dir), r.parent.get("time", float("nan")))
        d50 = s.get("sediment.d50")
        if d50 is None and s.get("sediment.distribution.kind") == "lognormal":
            d50 = "{} (log-normal, sigma_g {}, {} classes)".format(
                s.get("sediment.distribution.d50"), s.get("sediment.distribution.sigma_g"),
                s.get("sediment.distribution.classes"))
        elif d50 is None and r.classes():
            d50 = "{} classes".format(len(r.classes()))
        lines.append("| {} | {} | {} | {} | {} | {} |".format(
            r.name, r.model, d50, s.get("particles.spacing"), s.get("time.end"), parent))
    diff = differing_settings(runs)
    if len(runs) > 1:
        lines.append("")
        if diff:
            lines.append("Settings that differ between the runs:")
            lines.append("")
            lines.append("| key | " + " | ".join(r.name for r in runs) + " |")
            lines.append("|---|" + "---|" * len(runs))
            for k, values in diff:
                lines.append("| `{}` | ".format(k) + " | ".join("`{}`".format(v) for v in values) + " |")
        else:
            lines.append("The runs have the same settings.")
    lines.append("")

    def write(tmp):
        with open(tmp, "w") as f:
            f.write("\n".join(lines))

    save(os.path.join(out_dir, "report.md"), write)


def main():
    ap = argparse.ArgumentParser(prog="nigori report", description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="RUN", help="run directories")
    ap.add_argument("-o", "--out", required=True, metavar="DIR", help="report directory (created)")
    ap.add_argument("--nigori", default=None, help="nigori binary that draws the panels")
    ap.add_argument("--resolved", action="append", default=None, metavar="TOML",
                    help="per RUN, in order: its settings as nigori resolves them (\"\": its "
                    "case.resolved.toml as it stands)")
    a = ap.parse_args()
    if a.resolved is not None and len(a.resolved) != len(a.runs):
        sys.exit("error: {} --resolved files for {} runs".format(len(a.resolved), len(a.runs)))
    resolved = a.resolved or [None] * len(a.runs)
    runs = [Run(p, t or None) for p, t in zip(a.runs, resolved)]
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        sys.exit("error: two runs have the same directory name ({}); their panels would "
                 "overwrite each other".format(", ".join(names)))
    os.makedirs(a.out, exist_ok=True)
    draw_front(runs, os.path.join(a.out, "front.png"))
    draw_deposit(runs, os.path.join(a.out, "deposit.png"))
    draw_suspension(runs, os.path.join(a.out, "suspension.png"))
    graded = draw_classes(runs, os.path.join(a.out, "deposit_classes.png"),
                          os.path.join(a.out, "d50.png"))
    panels = {}
    for r in runs:
        panels[r.name] = draw_panels(a.nigori, r, os.path.join(a.out, "panels_{}.png".format(r.name)))
    write_report(runs, a.out, panels)
    print("report in {}: report.md, front.png, deposit.png, suspension.png, {}{}".format(
        a.out, "deposit_classes.png, d50.png, " if graded else "",
        ", ".join("panels_{}.png".format(n) for n in names if panels.get(n))))


if __name__ == "__main__":
    main()
