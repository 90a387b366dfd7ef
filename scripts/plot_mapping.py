#!/usr/bin/python3
"""Histograms of map-update time per depth scan (the paper's Fig. 6) from bench_mapping's CSV.

    scripts/plot_mapping.py mapping.csv [out.png]

One row of panels per map resolution (0.1 m, 0.2 m): insertPointCloud, InstanceMap rebuild and
dynamicEDT3D (rebuilt over the same 4 m region, and kept incrementally), in ms per scan.
"""
import csv
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    path = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else path.rsplit(".", 1)[0] + ".png"
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")

    series = [
        ("insert_ms", "OctoMap insertPointCloud"),
        ("instancemap_ms", "InstanceMap rebuild (R-tree, merged boxes)"),
        ("edt_local_ms", "dynamicEDT3D, region rebuilt"),
        ("edt_incremental_ms", "dynamicEDT3D, incremental"),
    ]
    resolutions = [("01", "0.1 m"), ("02", "0.2 m")]
    fig, axes = plt.subplots(len(resolutions), len(series), figsize=(16, 6.5), squeeze=False)
    for r, (suffix, label) in enumerate(resolutions):
        for c, (key, title) in enumerate(series):
            values = [float(row[f"{key}_{suffix}"]) for row in rows]
            ax = axes[r][c]
            ax.hist(values, bins=40, color=f"C{c}")
            med = statistics.median(values)
            ax.axvline(med, color="k", linestyle="--", linewidth=1)
            ax.set_title(f"{title}\n{label}: median {med:.3g} ms", fontsize=9)
            ax.set_xlabel("time per scan (ms)")
            if c == 0:
                ax.set_ylabel("scans")
    fig.suptitle(f"Map update time per depth scan, 4 m around the vehicle ({len(rows)} scans, forest world)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
