"""Hopper discharge segregation: ADS runs on transient FEM hopper fields, discharged samples,
x_i/x_f curves, the S calibration and its synthetic-twin reference.

Modules, each importing only those listed before it:

- :mod:`~granseg.hopper_ads.flows`: the flow file loaded, labelled with its balance
  (axisymmetric or planar), refined or coarsened;
- :mod:`~granseg.hopper_ads.diffusivity`: the shear-rate diffusivity closure, a number or a
  field;
- :mod:`~granseg.hopper_ads.discharge`: the ADS run over a discharge and its discharged samples;
- :mod:`~granseg.hopper_ads.calibration`: the calibration error and optimum of the percolation
  length, the synthetic twin's noise and the discharge-curve CSVs;
- :mod:`~granseg.hopper_ads.measures`: the Fig. 10 measures (surface segregation, excess order,
  arrivals at the outlet);
- :mod:`~granseg.hopper_ads.order`: the order-sensitivity study over (S, D) pairs.

Every public name is also importable from this package, ``granseg.hopper_ads``.
"""

from .calibration import (
    CURVE_COLUMNS,
    add_noise,
    calibrate,
    mean_abs_difference,
    read_curve_csv,
    reference_kind,
    write_curve_csv,
)
from .diffusivity import cell_shear_rate, shear_diffusivity, shear_diffusivity_field
from .discharge import cumulative, discharge_samples, run_discharge
from .flows import GEOMETRIES, coarsen_flow, open_flow, refine_flow, section_flow
from .measures import (
    arrival_comparison,
    description_measures,
    excess_order,
    first_arrival,
    surface_layer,
    surface_segregation,
)
from .order import order_pairs, order_run, order_sensitivity

__all__ = [
    "CURVE_COLUMNS", "GEOMETRIES", "add_noise", "arrival_comparison", "calibrate",
    "cell_shear_rate", "coarsen_flow", "cumulative", "description_measures", "discharge_samples",
    "excess_order", "first_arrival", "mean_abs_difference", "open_flow", "order_pairs",
    "order_run", "order_sensitivity", "read_curve_csv", "reference_kind", "refine_flow",
    "run_discharge", "section_flow", "shear_diffusivity", "shear_diffusivity_field",
    "surface_layer", "surface_segregation", "write_curve_csv",
]
