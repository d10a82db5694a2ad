"""Drum FEM flow benchmark: wall time, figures and the Table 1 mesh study on this machine.

Run single-threaded (OMP_NUM_THREADS=1 MKL_NUM_THREADS=1):

    python benchmarks/bench_fem.py --out results/benchmarks/fem_drum.json \
        [--sizes 0.006 0.0045 0.003]

Records machine, package versions and git revision beside the numbers.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np
import scipy
import skfem

from granseg import io as gio
from granseg import metadata
from granseg.fem import drum
from granseg.studies import mesh_convergence


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="JSON file to write")
    ap.add_argument("--sizes", type=float, nargs="*", default=[0.006, 0.0045, 0.003],
                    help="surface element sizes (m) of the mesh study")
    ap.add_argument("--rheology", default="drucker_prager")
    args = ap.parse_args(argv)
    params = drum.DrumParameters(rheology=args.rheology)
    t0 = time.perf_counter()
    study = mesh_convergence.drum_mesh_study(params, args.sizes)
    out = {
        "machine": platform.platform(), "processor": platform.processor(),
        "cpu_count": os.cpu_count(), "omp_num_threads": os.environ.get("OMP_NUM_THREADS"),
        "python": platform.python_version(), "numpy": np.__version__,
        "scipy": scipy.__version__, "scikit-fem": skfem.__version__,
        "granseg": metadata.source("benchmark"), "study": study,
        "total_wall_time_s": time.perf_counter() - t0,
    }
    gio.write_text(json.dumps(out, indent=2) + "\n", args.out)
    for r in study["levels"]:
        print(f"h={r['element_size_m']:.4g} m  elements={r['elements']}  "
              f"time={r['wall_time_s']:.1f} s  delta0={r['delta0_m'] * 1e3:.2f} mm  "
              f"diff={r['difference_to_finer']}")


if __name__ == "__main__":
    main()
