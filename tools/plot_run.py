#!/usr/bin/python3
"""The pictures of a coupled run, from its run folder (dem.h5, lbm.h5, series.csv):

  fig3_displacement.png  particles coloured by horizontal displacement at four instants (seed Fig. 3)
  fig4_events.png        accumulated fracture events, sized by released energy, coloured by mode (Fig. 4)
  fig5_pressure.png      fluid pressure where there is fluid, at four instants (Fig. 5)
  timeseries.png         borehole pressure and broken bonds against time

    plot_run.py RUN_FOLDER [--instants N]
"""
import argparse
import csv
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402


def pick(keys, n):
    """n output groups spread evenly over the run, the last included."""
    keys = sorted(keys)
    if len(keys) <= n:
        return keys
    return [keys[int(round(i))] for i in np.linspace(0, len(keys) - 1, n)]


def discs(ax, x, r, extent, values=None, cmap="coolwarm", vmin=None, vmax=None, color="0.8"):
    """Discs at their true size (data units), framed by `extent` (the lattice's box, x0, x1, y0,
    y1) and the discs themselves: framed by the discs alone, one settling disc filled the frame."""
    d = 2 * r
    coll = EllipseCollection(d, d, np.zeros_like(d), units="xy", offsets=x,
                             offset_transform=ax.transData, linewidths=0)
    if values is None:
        coll.set_facecolor(color)
    else:
        coll.set_array(values)
        coll.set_cmap(cmap)
        coll.set_clim(vmin, vmax)
    ax.add_collection(coll)
    ax.set_xlim(min(extent[0], x[:, 0].min() - r.max()), max(extent[1], x[:, 0].max() + r.max()))
    ax.set_ylim(min(extent[2], x[:, 1].min() - r.max()), max(extent[3], x[:, 1].max() + r.max()))
    ax.set_aspect("equal")
    return coll


def fig_displacement(dem, out, n, extent):
    groups = pick(dem["particles"].keys(), n)
    last = dem["particles"][groups[-1]]
    lim = np.abs(last["displacement"][:, 0]).max() or 1.0
    fig, axes = plt.subplots(1, len(groups), figsize=(4 * len(groups), 4.2), squeeze=False)
    for ax, g in zip(axes[0], groups):
        grp = dem["particles"][g]
        coll = discs(ax, grp["x"][...], grp["r"][...], extent, grp["displacement"][:, 0], vmin=-lim,
                     vmax=lim)
        ax.set_title("t = %.4g, %d broken" % (grp.attrs["time"], grp.attrs["broken_bonds"]))
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(coll, ax=axes[0].tolist(), shrink=0.8, label="horizontal displacement")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def fig_events(dem, out, extent):
    first = dem["particles"][sorted(dem["particles"].keys())[0]]
    ev = dem["events"]
    fig, ax = plt.subplots(figsize=(6.5, 6))
    discs(ax, first["x"][...], first["r"][...], extent, color="0.9")
    if ev["time"].shape[0]:
        xy, energy, mode = ev["x"][...], ev["energy"][...], ev["mode"][...]
        size = 8 + 200 * energy / energy.max()
        for code, name, color in ((0, "tensile", "tab:blue"), (1, "shear", "tab:red")):
            sel = mode == code
            ax.scatter(xy[sel, 0], xy[sel, 1], s=size[sel], c=color, alpha=0.6, edgecolors="none",
                       label="%s (%d)" % (name, sel.sum()))
        ax.legend(loc="upper right", title="size: released energy")
    ax.set_title("accumulated fracture events")
    ax.set_xticks([])
    ax.set_yticks([])
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def lattice_extent(lbm):
    """The lattice's box in model units: x0, x1, y0, y1."""
    nx, ny, dx = int(lbm.attrs["nx"]), int(lbm.attrs["ny"]), float(lbm.attrs["dx"])
    x0, y0 = float(lbm.attrs["x0"]), float(lbm.attrs["y0"])
    return (x0, x0 + nx * dx, y0, y0 + ny * dx)


def fig_pressure(lbm, out, n):
    groups = pick(lbm["fields"].keys(), n)
    extent = lattice_extent(lbm)
    fields = [lbm["fields"][g] for g in groups]
    # Fluid is node kind 0, and 3 where closed pores are skipped (each at its lumped pressure).
    wet = [np.isin(f["kind"][...], (0, 3)) for f in fields]
    # A few pressure spikes in sub-node pores would wash out the scale: clip at the 99.5th percentile.
    pmax = max(np.percentile(f["p"][...][w], 99.5) for f, w in zip(fields, wet)) or 1.0
    fig, axes = plt.subplots(1, len(groups), figsize=(4 * len(groups), 4.2), squeeze=False)
    for ax, f, w in zip(axes[0], fields, wet):
        p = np.ma.masked_where(~w, f["p"][...])
        im = ax.imshow(p, origin="lower", extent=extent, cmap="viridis", vmin=0, vmax=pmax,
                       interpolation="nearest")
        ax.set_facecolor("0.15")
        ax.set_title("t = %.4g" % f.attrs["time"])
        ax.set_xticks([])
        ax.set_yticks([])
    fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8, label="fluid pressure (gauge)")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def fig_series(path, out):
    """Draws the series to `out`; False, and nothing drawn, when it has no row yet."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return False
    t = np.array([float(r["time"]) for r in rows])
    p = np.array([float(r["borehole_pressure"]) for r in rows])
    b = np.array([float(r["broken_bonds"]) for r in rows])
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(t, p, color="tab:blue")
    ax.set_xlabel("time")
    ax.set_ylabel("borehole pressure", color="tab:blue")
    ax2 = ax.twinx()
    ax2.plot(t, b, color="tab:red")
    ax2.set_ylabel("broken bonds", color="tab:red")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def instant_count(text):
    n = int(text)
    if n < 1:
        raise argparse.ArgumentTypeError("must be at least 1, got %d" % n)
    return n


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--instants", type=instant_count, default=4,
                    help="instants of figures 3 and 5 (at least 1; default 4)")
    args = ap.parse_args()
    dem_path, lbm_path = os.path.join(args.run, "dem.h5"), os.path.join(args.run, "lbm.h5")
    for path in (dem_path, lbm_path):
        if not os.path.exists(path):
            print("plot_run.py: %s is missing: is %s a run folder?" % (path, args.run), file=sys.stderr)
            return 2
    # A run stopped before its first output leaves files without fields; a damaged file does not
    # open.
    path = lbm_path
    try:
        with h5py.File(lbm_path, "r") as lbm:  # its attributes are written as the run starts
            extent = lattice_extent(lbm)
        path = dem_path
        with h5py.File(dem_path, "r") as dem:
            fig_displacement(dem, os.path.join(args.run, "fig3_displacement.png"), args.instants,
                             extent)
            fig_events(dem, os.path.join(args.run, "fig4_events.png"), extent)
        path = lbm_path
        with h5py.File(lbm_path, "r") as lbm:
            fig_pressure(lbm, os.path.join(args.run, "fig5_pressure.png"), args.instants)
    except (OSError, KeyError) as e:
        print("plot_run.py: %s has nothing to draw (a run stopped before its first output, or a "
              "damaged file): %s" % (path, e), file=sys.stderr)
        return 1
    series = os.path.join(args.run, "series.csv")
    if os.path.exists(series):
        try:
            if not fig_series(series, os.path.join(args.run, "timeseries.png")):
                print("plot_run.py: %s has no row yet: no timeseries.png" % series)
        except (KeyError, TypeError, ValueError) as e:
            print("plot_run.py: %s is not a run's series (time, borehole_pressure, broken_bonds): "
                  "%s" % (series, e), file=sys.stderr)
            return 1
    print("plot_run.py: pictures written to %s" % args.run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
