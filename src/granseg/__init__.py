"""granseg: granular size segregation from a bulk flow field.

A finite element flow run (scikit-fem) produces a bulk velocity field; an
advection-diffusion-segregation (ADS) solver transports the fines concentration
in it. The two meet in a NetCDF file contract (see ``granseg.io``).
"""

__version__ = "0.1.0"
