"""One registry of CF metadata for every variable granseg writes, plus run provenance.

Writers take attributes from :data:`VARIABLES` instead of scattering literals, so a
name has one unit and one long name across the whole project.
"""

from __future__ import annotations

import functools
import hashlib
import subprocess
from pathlib import Path

from . import __version__

CONVENTIONS = "CF-1.11"
REFERENCES = (
    "Liu, Gonzalez & Wassgren, Modeling granular material segregation using a combined finite "
    "element method and advection-diffusion-segregation equation model"
)

#: Reference of the model time axis. CF (4.4) wants time as ``<unit> since <reference>``; model
#: time has no calendar date, so the reference is a placeholder standing for the start of the
#: run: the stored values are seconds of model time. Year 1 of the proleptic Gregorian calendar
#: exists in every CF reader (``since 0``, year 0, does not: xarray cannot decode it).
TIME_REFERENCE = "0001-01-01 00:00:00"
TIME_UNITS = f"seconds since {TIME_REFERENCE}"

#: CF attributes by variable name.
#:
#: ``x``, ``y`` are plane Cartesian distances (m) in the lab frame. ``axis = X / Y`` without a
#: standard name reads as longitude / latitude in CF (4.1, 4.2); ``projection_x_coordinate`` /
#: ``projection_y_coordinate`` are CF's names for distances along the x / y axis of a plane
#: (canonical unit m). No ``grid_mapping`` is given: the plane is not tied to the Earth.
VARIABLES: dict[str, dict[str, str]] = {
    "x": {"units": "m", "long_name": "horizontal position (radius r when axisymmetric)",
          "standard_name": "projection_x_coordinate", "axis": "X"},
    "y": {"units": "m", "long_name": "vertical position, gravity along -y",
          "standard_name": "projection_y_coordinate", "axis": "Y"},
    "time": {"units": TIME_UNITS, "calendar": "proleptic_gregorian",
             "units_metadata": "leap_seconds: none", "standard_name": "time",
             "long_name": f"model time since the start of the run (reference {TIME_REFERENCE} "
                          "is a placeholder, not a calendar date)",
             "axis": "T"},
    "velocity_x": {"units": "m s-1", "long_name": "bulk velocity, x (radial) component"},
    "velocity_y": {"units": "m s-1", "long_name": "bulk velocity, y (vertical) component"},
    "material_fraction": {
        "units": "1",
        "long_name": "fraction of the cell holding granular material (Eulerian volume fraction)",
    },
    "outlet": {"units": "1", "long_name": "cell through which material leaves the vessel (0/1)"},
    "concentration_small": {
        "units": "1",
        "long_name": "volume concentration of small particles (fines), c_s",
    },
    "discharged_mass_fraction": {
        "units": "1",
        "long_name": "cumulative discharged mass over initial mass, M/M_total",
    },
    "discharged_fines_fraction": {
        "units": "1",
        "long_name": "fines mass fraction of the material discharged during each output interval",
    },
    "shear_rate": {"units": "s-1", "long_name": "shear rate magnitude used for percolation"},
    "pressure": {"units": "Pa", "long_name": "pressure (mean compressive stress)"},
    "viscosity": {"units": "Pa s", "long_name": "effective (regularised plastic) viscosity"},
}


def attrs(name: str) -> dict[str, str]:
    """CF attributes of variable ``name`` (a copy, safe to extend)."""
    try:
        return dict(VARIABLES[name])
    except KeyError:
        raise KeyError(f"no CF metadata registered for variable {name!r}") from None


@functools.cache
def git_revision() -> str:
    """Git revision of the source tree (with ``-dirty``), or ``unknown`` outside a checkout."""
    root = Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--abbrev=12"],
            cwd=root, capture_output=True, text=True, timeout=10, check=True,
        )
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def source(what: str) -> str:
    """CF ``source`` attribute: what produced the file, with version and revision."""
    return f"granseg {__version__} ({git_revision()}): {what}"


def sha256(path: str | Path, chunk: int = 1 << 20) -> str:
    """Hex SHA-256 of a file."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()
