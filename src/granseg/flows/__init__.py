"""Sources of bulk flow fields for the ADS solver.

:mod:`granseg.flows.analytic` holds closed-form kinematic fields (a sheared layer, the thin-layer
"lens" model of a half-full rotating drum, solid-body rotation), each returned as a contract
flow-field dataset (see :mod:`granseg.io`).
"""
