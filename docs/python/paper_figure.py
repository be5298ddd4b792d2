#!/usr/bin/env python3
"""The paper's Fig. 8 with the Python module `tra` and matplotlib: the roll error e_phi = phi - phi_d
of the PID (dashed) and of the AISMC (solid) in Case 1 (a) and Case 2 (b), from the study files
studies/case1.ini and studies/case2.ini, with each run's RMSE in the legend (Table I's figures).

usage: PYTHONPATH=build/python python3 docs/python/paper_figure.py OUT.png [STUDIES_DIR]
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import tra  # noqa: E402


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__.strip().splitlines()[-1])
    out = sys.argv[1]
    studies = sys.argv[2] if len(sys.argv) == 3 else os.path.join(os.path.dirname(__file__), "..", "..", "studies")
    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, case, label in zip(axes, ("case1", "case2"), ("(a) Case 1", "(b) Case 2")):
        for controller, style in (("pid", "--"), ("aismc", "-")):
            run = tra.simulate(os.path.join(studies, case + ".ini"), controller__type=controller)
            if run["status"] != "ok":
                sys.exit(f"paper_figure.py: {case} {controller}: {run['status']}: {run['message']}")
            traj = run["trajectory"]
            error_deg = np.degrees(traj["phi"] - traj["phi_ref"])
            rmse = run["metrics"]["rmse_deg"]
            ax.plot(traj["t"], error_deg, style, label=f"{controller.upper()} (RMSE {rmse:.4g} deg)")
        ax.set_ylabel("e_phi [deg]")
        ax.set_title(label, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend()
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
