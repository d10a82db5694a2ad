"""Elastic compressibility and plastic dilatancy in the drum: do E, nu and psi move the flow?

The drum flow of :mod:`granseg.fem.drum` is isochoric and rigid-plastic; the paper's Abaqus model
is elasto-plastic Mohr–Coulomb with Young's modulus E, Poisson's ratio nu and a dilation angle psi.
This module measures, on the converged drum mesh and free surface, how the velocity field changes
when the two volumetric effects of that model are put into the continuity equation.

Physics. Mass balance, steady in the lab frame: ``div(rho u) = 0`` with the density following
the elastic bulk modulus, ``rho = rho_0 (1 + p / K)``, ``K = E / (3 (1 - 2 nu))``, and the volume
rate of a non-associated Mohr–Coulomb (Drucker–Prager in plane strain) flow rule,

.. math::

    \\dot\\varepsilon_v = \\nabla\\cdot u = \\dot\\varepsilon_v^p + \\dot\\varepsilon_v^e,
    \\qquad \\dot\\varepsilon_v^p = \\sin\\psi \\, \\dot\\gamma_{eq}, \\qquad
    \\dot\\varepsilon_v^e = -\\frac{1}{K}\\frac{Dp}{Dt} = -\\frac{u\\cdot\\nabla p}{K},

so that

.. math::

    \\nabla\\cdot u = s(u, p) = \\sin\\psi\\, \\dot\\gamma_{eq} - \\frac{u\\cdot\\nabla p}{K}.

``gamma_dot_eq = |d1 - d2| = sqrt(2 D':D')`` is the maximum engineering shear strain rate in the
plane (``d1, d2`` the in-plane principal strain rates, ``D'`` the in-plane deviator of ``D(u)``):
with the plane-strain Mohr–Coulomb plastic potential ``(s1 - s3)/2 - (s1 + s3)/2 sin psi`` the
flow rule gives ``(d1 + d2) = sin psi (d1 - d2)`` with extension positive, i.e. a positive
``psi`` **increases** the volume (dilation). It is the shear rate of the rheology (``|du/dy|`` in
simple shear). ``p`` is the solved in-plane mean pressure (compressive positive), so material
carried towards higher pressure contracts.

Approximations (each makes the estimate of the effect larger or leaves it unchanged):
``K = E / (3 (1 - 2 nu))`` is the 3-D bulk modulus, the smaller (more compressible) of it and the
plane-strain in-plane modulus ``E / (2 (1 + nu)(1 - 2 nu))``; ``p / K << 1`` is dropped from
``1 + p / K``; the whole deformation rate counts as plastic (a rigid-plastic bed creeps at
``gamma_dot ~ lambda``, where a Mohr–Coulomb bed would not dilate); the flow is taken as steady on
the converged geometry, so ``Dp/Dt = u . grad p``. Shear elasticity (G) does not enter a steady
mass balance; it is measured separately in :mod:`granseg.fem.evp_layer`.

Discretisation and iteration. The source enters the continuity equation of the Taylor–Hood
problem, ``R_p = -int q (div u - s)`` (:meth:`granseg.fem.forms.PlanarFlow.set_volume_source`),
with the viscous stress on the in-plane deviator (``deviatoric=True``) so that ``p`` stays the
mean pressure. Starting from the isochoric solution, ``s`` is evaluated at the quadrature points
from the current ``(u, p)`` and the Newton solve repeated (Picard updates of ``s``) until the
source changes by less than ``picard_tol`` of its maximum. The free surface is held at its
isochoric position: with ``int s dA != 0`` material leaves through it (``u . n != 0``), which is
what a sustained dilation does to a bed.

What a net source means. ``int s dA / A`` (s-1) is the rate at which the section's volume would
grow. At the critical state, real granular flow is isochoric (the dilation angle tends to zero
with accumulated shear); a constant psi has no steady state, the bed swells without bound.
The measured ``int s dA / A`` therefore gives the fill-level drift a constant psi would cause, not
a property of the steady flow.

Interpretation of the measured sizes (3 mm mesh). E and nu change the velocity by ~1e-4, as
the estimate ``omega R rho g / K ~ 6e-4 s-1`` against the layer's ``~20 s-1`` suggests. psi =
0.1 deg changes it by ~2e-2, an order of magnitude more than ``sin(psi) ~ 2e-3``: the imposed
dilation shifts the mean pressure in the layer by ~0.1 Pa (about ``2 mu p sin(psi)``), and in
this model the flowing layer's only rate sensitivity is the viscosity floor eta_min (its secant
viscosity is ~15 eta_min), so a small stress change gives a larger change of shear rate. This is
a diagnosis of this model's response, not a property of the paper's rate-independent one.

Public API: :func:`bulk_modulus`, :func:`shear_modulus`, :func:`volume_source`,
:func:`solve_with_source`, :func:`compare_states`, :func:`drum_check`, :func:`run_check` (the
drum runs and the 1-D layer of :mod:`granseg.fem.evp_layer` from a stored drum run) and
:func:`write_check`.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from skfem import BilinearForm, FacetBasis, Functional, LinearForm, asm
from skfem.helpers import dot

from ..errors import ConvergenceError, ParameterError
from ..progress import members, report
from . import drum as fd
from . import evp_layer
from .mesh import DrumMesh


def bulk_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """Elastic bulk modulus ``K = E / (3 (1 - 2 nu))`` (Pa); ``inf`` when ``E`` is ``inf``."""
    E, nu = float(youngs_modulus), float(poisson_ratio)
    if not E > 0:
        raise ParameterError(f"youngs_modulus must be > 0, got {youngs_modulus!r}")
    if not 0.0 <= nu < 0.5:
        raise ParameterError(f"poisson_ratio must be in [0, 0.5), got {poisson_ratio!r}")
    return E / (3.0 * (1.0 - 2.0 * nu))


def shear_modulus(youngs_modulus: float, poisson_ratio: float) -> float:
    """Elastic shear modulus ``G = E / (2 (1 + nu))`` (Pa)."""
    bulk_modulus(youngs_modulus, poisson_ratio)  # validates
    return float(youngs_modulus) / (2.0 * (1.0 + float(poisson_ratio)))


# ----------------------------------------------------------------------------------------------
# the source and the perturbed solve
# ----------------------------------------------------------------------------------------------


PRESSURES = ("lithostatic", "solved")


def _lithostatic_gradient(problem, step: float = 1e-7):
    """grad p (Pa m-1) of the problem's given yield pressure at the quadrature points, by
    central differences of step ``step`` (m); cached on the problem (the geometry is fixed)."""
    if getattr(problem, "_grad_py", None) is None:
        if problem.yield_pressure is None:
            raise ParameterError("pressure='lithostatic' needs a problem with a yield_pressure")
        x = np.asarray(problem.pbasis.global_coordinates())
        g = np.zeros_like(x)
        for i in range(2):
            e = np.zeros((2,) + (1,) * (x.ndim - 1))
            e[i] = step
            g[i] = (problem.yield_pressure(x + e) - problem.yield_pressure(x - e)) / (2 * step)
        problem._grad_py = g
    return problem._grad_py


def volume_source(problem, u, p, bulk: float, dilation_angle_deg: float,
                  pressure: str = "lithostatic"):
    """``s = sin(psi) gamma_dot_eq - u . grad p / K`` (s-1) at the quadrature points.

    Parameters
    ----------
    problem : PlanarFlow
        With ``deviatoric=True`` (``gamma_dot_eq`` is then the deviatoric shear rate).
    u, p : arrays
        Velocity (m s-1) and pressure (Pa) DOFs.
    bulk : float
        K (Pa); ``inf`` switches the elastic part off.
    dilation_angle_deg : float
        psi (deg), >= 0.
    pressure : str
        Pressure of the elastic term: ``lithostatic`` (the given ``rho g cos(theta) d`` that sets
        the yield stress and the wall friction of the drum model; fixed on the geometry) or
        ``solved`` (the P1 mean pressure of the current iterate; its gradient feeds back through
        the continuity equation, and the Picard updates diverged at K / 100 [measured]).

    Returns
    -------
    s, dilatant, elastic : arrays (nelems, nqp)
        The source and its two parts (s-1).
    """
    if not dilation_angle_deg >= 0 or not dilation_angle_deg < 90:
        raise ParameterError(f"dilation_angle must be in [0, 90) deg, got {dilation_angle_deg!r}")
    if not bulk > 0:
        raise ParameterError(f"bulk modulus must be > 0, got {bulk!r}")
    if pressure not in PRESSURES:
        raise ParameterError(f"pressure must be one of {PRESSURES}, got {pressure!r}")
    f = problem.fields(u, p)
    gamma_eq = np.sqrt(np.maximum(f["g2"], 0.0))
    dil = np.sin(np.radians(dilation_angle_deg)) * gamma_eq
    if np.isinf(bulk):
        ela = np.zeros_like(dil)
    else:
        gp = (_lithostatic_gradient(problem) if pressure == "lithostatic"
              else problem.pbasis.interpolate(p).grad)
        ela = -np.einsum("i...,i...->...", np.asarray(f["uu"]), gp) / bulk
    return dil + ela, dil, ela


def solve_with_source(problem, u0, p0, bulk: float, dilation_angle_deg: float,
                      picard_tol: float = 1e-3, picard_max_iter: int = 10,
                      newton_tol: float = 1e-10, newton_max_iter: int = 60,
                      u_scale: float = 1.0, pressure: str = "lithostatic",
                      progress=None) -> dict:
    """Picard updates of the volume source around Newton solves, from ``(u0, p0)``
    (``progress``, a :class:`granseg.progress.Progress`, hears each update as a share of
    ``picard_max_iter``).

    Returns a dict with ``u``, ``p`` (DOFs), ``source`` (the source the returned state solves)
    and its parts ``dilatant``, ``elastic`` (quadrature values, s-1),
    ``picard_iterations``, ``picard_changes`` (max change of ``s`` over max ``|s|`` per update)
    and ``newton_iterations``. Raises :class:`ConvergenceError` if the source has not settled to
    ``picard_tol`` within ``picard_max_iter`` updates.
    """
    if not problem.deviatoric:
        raise ParameterError("solve_with_source needs a PlanarFlow with deviatoric=True")
    u, p = np.asarray(u0, float).copy(), np.asarray(p0, float).copy()
    s, dil, ela = volume_source(problem, u, p, bulk, dilation_angle_deg, pressure)
    changes, newton_its = [], []
    for _ in range(picard_max_iter):
        problem.set_volume_source(s)
        r = problem.newton(u, p, tol=newton_tol, max_iter=newton_max_iter, u_scale=u_scale)
        u, p = r.u, r.p
        newton_its.append(r.iterations)
        s_used, dil_used, ela_used = s, dil, ela
        s, dil, ela = volume_source(problem, u, p, bulk, dilation_angle_deg, pressure)
        scale = max(float(np.max(np.abs(s))), 1e-300)
        changes.append(float(np.max(np.abs(s - s_used))) / scale)
        report(progress, len(changes) / picard_max_iter,
               f"Picard update {len(changes)}: source change {changes[-1]:.2e}")
        if changes[-1] < picard_tol:
            break
    else:
        problem.set_volume_source(None)
        err = ConvergenceError(
            f"volume source not settled after {picard_max_iter} Picard updates: changes "
            + "[" + ", ".join(f"{c:.2e}" for c in changes) + f"] > {picard_tol:.1e}")
        err.history = changes
        raise err
    problem.set_volume_source(None)
    # the source the returned state solves (the last update differs by picard_changes[-1])
    return {"u": u, "p": p, "source": s_used, "dilatant": dil_used, "elastic": ela_used,
            "picard_iterations": len(changes), "picard_changes": changes,
            "newton_iterations": newton_its}


def _area_integral(problem, values) -> float:
    return float(np.sum(asm(LinearForm(lambda q, w: w.s * q), problem.pbasis, s=values)))


def boundary_flux(problem, drum_mesh: DrumMesh, u) -> dict:
    """``int u . n ds`` (m2 s-1 per metre of depth) over the free surface, over the wall and in
    total (``n`` the outward facet normal of the mesh)."""
    out = {}
    for name in ("free_surface", "wall"):
        fb = FacetBasis(problem.mesh, problem.ubasis.elem, facets=drum_mesh.boundaries[name],
                        intorder=problem.ubasis.intorder if hasattr(problem.ubasis, "intorder")
                        else 4)
        out[name] = float(asm(Functional(lambda w: dot(w.uu, w.n)), fb, uu=fb.interpolate(u)))
    out["total"] = out["free_surface"] + out["wall"]
    return out


def compare_states(problem, u_ref, u) -> dict:
    """Relative change of a velocity field: ``max |u - u_ref| / max |u_ref|`` over the nodes and
    ``||u - u_ref||_L2 / ||u_ref||_L2`` (both 1)."""
    b = problem.ubasis
    if not hasattr(problem, "_Mu"):
        problem._Mu = asm(BilinearForm(lambda a, v, w: dot(a, v)), b)
    M = problem._Mu
    du = np.asarray(u) - np.asarray(u_ref)

    def mag(x):
        return np.hypot(x[b.nodal_dofs[0]], x[b.nodal_dofs[1]])

    return {"max_rel": float(np.max(mag(du)) / np.max(mag(np.asarray(u_ref)))),
            "l2_rel": float(np.sqrt(du @ (M @ du)) / np.sqrt(u_ref @ (M @ u_ref)))}


def _describe(sol: fd.DrumSolution) -> dict:
    prof = fd.surface_profile(sol)
    return {"delta0_m": float(np.nanmax(prof["delta"])), "x_m": prof["x"],
            "u_s_m_s": prof["u_s"]}


def drum_check(sol: fd.DrumSolution, youngs_modulus: float, poisson_ratio: float,
               dilation_angle_deg: float, exaggerated_modulus_factor: float,
               exaggerated_dilation_angle_deg: float, picard_tol: float = 1e-3,
               picard_max_iter: int = 10, newton_tol: float = 1e-10, progress=None) -> dict:
    """The drum runs: isochoric re-solve and the compressible + dilatant cases on its geometry
    (``progress``, a :class:`granseg.progress.Progress`, hears each case as an equal share).

    Cases: ``paper`` (E, nu, psi), ``elastic_only`` (E, nu, psi = 0), ``dilatant_only`` (psi,
    K = inf), ``exaggerated_modulus`` (E x ``exaggerated_modulus_factor``, psi) and
    ``exaggerated_dilation`` (E, ``exaggerated_dilation_angle_deg``). Each reports the relative
    velocity change against the isochoric solution on the same mesh, the change of delta0 and of
    the surface speed profile, the net volume source ``int s dA / A`` (s-1) and its parts, and the
    flux balance ``int u . n ds`` against ``int s dA``.

    Returns
    -------
    dict
        SI units; ``profiles`` holds the surface speed profiles (m s-1) of every case.
    """
    t0 = time.perf_counter()
    params = sol.params
    problem = fd.flow_problem(params, sol.drum, params.regularisation)
    problem.deviatoric = True
    u_scale = params.omega * params.radius
    r0 = problem.newton(sol.u, sol.p, tol=newton_tol, max_iter=30, u_scale=u_scale)
    iso = fd.DrumSolution(params, sol.drum, problem, r0.u, r0.p, sol.history, 0.0)
    ref = _describe(iso)
    stored = fd.surface_profile(sol)
    area = sol.drum.area()
    K = bulk_modulus(youngs_modulus, poisson_ratio)
    cases = {
        "paper": (K, dilation_angle_deg),
        "elastic_only": (K, 0.0),
        "dilatant_only": (np.inf, dilation_angle_deg),
        "exaggerated_modulus": (K * float(exaggerated_modulus_factor), 0.0),
        "exaggerated_dilation": (K, float(exaggerated_dilation_angle_deg)),
        "paper_solved_pressure": (K, dilation_angle_deg),
    }
    out = {
        "youngs_modulus_Pa": float(youngs_modulus), "poisson_ratio": float(poisson_ratio),
        "bulk_modulus_Pa": K, "dilation_angle_deg": float(dilation_angle_deg),
        "exaggerated_modulus_factor": float(exaggerated_modulus_factor),
        "exaggerated_dilation_angle_deg": float(exaggerated_dilation_angle_deg),
        "picard_tol": picard_tol, "newton_tol": newton_tol, "elements": sol.drum.elements,
        "area_m2": area,
        "isochoric": {
            "delta0_m": ref["delta0_m"],
            "peak_surface_speed_m_s": float(np.max(ref["u_s_m_s"])),
            "newton_iterations": r0.iterations,
            # the stored run (viscous stress on D) against the re-solve with the stress on the
            # deviator D' (equal in the continuum when div u = 0): a discretisation difference,
            # shrinking with the mesh; every case below is compared with the re-solve itself
            "change_vs_stored": compare_states(problem, sol.u, r0.u),
            "delta0_stored_m": float(np.nanmax(stored["delta"])),
            "surface_speed_vs_stored_max_rel": float(
                np.max(np.abs(stored["u_s"] - ref["u_s_m_s"])) / np.max(np.abs(ref["u_s_m_s"]))),
            "net_source_s-1": _area_integral(problem, volume_source(
                problem, r0.u, r0.p, np.inf, 0.0)[0]) / area,
            "boundary_flux_m2_s": boundary_flux(problem, sol.drum, r0.u)["total"],
        },
        "cases": {},
        "profiles": {"x_m": ref["x_m"].tolist(), "isochoric": ref["u_s_m_s"].tolist(),
                     "stored": stored["u_s"].tolist()},
    }
    parts = members(progress, [1] * len(cases), [f"case {name}" for name in cases])
    for (name, (bulk, psi)), part in zip(cases.items(), parts, strict=True):
        pressure = "solved" if name.endswith("solved_pressure") else "lithostatic"
        r = solve_with_source(problem, r0.u, r0.p, bulk, psi, picard_tol=picard_tol,
                              picard_max_iter=picard_max_iter, newton_tol=newton_tol,
                              u_scale=u_scale, pressure=pressure, progress=part)
        report(part, 1.0, f"{r['picard_iterations']} Picard updates", force=True)
        st = fd.DrumSolution(params, sol.drum, problem, r["u"], r["p"], sol.history, 0.0)
        d = _describe(st)
        flux = boundary_flux(problem, sol.drum, r["u"])
        net = _area_integral(problem, r["source"])
        du_s = d["u_s_m_s"] - ref["u_s_m_s"]
        out["cases"][name] = {
            "bulk_modulus_Pa": bulk, "dilation_angle_deg": psi, "elastic_pressure": pressure,
            "velocity_change": compare_states(problem, r0.u, r["u"]),
            "delta0_m": d["delta0_m"],
            "delta0_change_m": d["delta0_m"] - ref["delta0_m"],
            "delta0_change_rel": d["delta0_m"] / ref["delta0_m"] - 1.0,
            "surface_speed_change_max_rel": float(np.max(np.abs(du_s))
                                                  / np.max(np.abs(ref["u_s_m_s"]))),
            "net_source_s-1": net / area,
            "net_source_dilatant_s-1": _area_integral(problem, r["dilatant"]) / area,
            "net_source_elastic_s-1": _area_integral(problem, r["elastic"]) / area,
            "max_abs_source_s-1": float(np.max(np.abs(r["source"]))),
            "boundary_flux_m2_s": flux,
            "flux_balance_error": (flux["total"] - net) / max(abs(net), 1e-300),
            "picard_iterations": r["picard_iterations"],
            "picard_changes": r["picard_changes"],
            "newton_iterations": r["newton_iterations"],
        }
        out["profiles"][name] = d["u_s_m_s"].tolist()
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def layer_from_drum(summary: dict, youngs_modulus: float, poisson_ratio: float,
                    cells: int = 100) -> evp_layer.Layer:
    """The 1-D layer (:class:`granseg.fem.evp_layer.Layer`) of a drum run: ``H = delta0_m``,
    ``theta = repose_angle_deg`` and the rheology of ``summary.json``;
    ``G = E / (2 (1 + nu))``."""
    known = fd.DrumParameters.__dataclass_fields__
    pr = fd.DrumParameters(**{k: v for k, v in summary["parameters"].items() if k in known})
    if pr.rheology != "drucker_prager":
        raise ParameterError(f"the EVP layer uses the Drucker-Prager rheology, got "
                             f"{pr.rheology!r}")
    return evp_layer.Layer(depth=float(summary["delta0_m"]),
                           angle_deg=float(summary["repose_angle_deg"]),
                           density=pr.density, gravity=pr.gravity, rheology=pr.make_rheology(),
                           shear_modulus=shear_modulus(youngs_modulus, poisson_ratio),
                           cells=int(cells))


def run_check(native_path, summary_path, material: dict, settings: dict,
              progress=None) -> dict:
    """Both checks of a stored drum run (``solve_flow``'s ``native.vtu`` and ``summary.json``;
    ``progress``, a :class:`granseg.progress.Progress`, hears the drum cases as half the work
    and the layer's two start-up runs as the other half, their measured shares).

    Parameters
    ----------
    material : dict
        ``scenes.drum.material``: ``youngs_modulus`` (Pa), ``poisson_ratio`` (1),
        ``dilation_angle`` (deg).
    settings : dict
        ``scenes.drum.elastic_check``: ``exaggerated_modulus_factor``,
        ``exaggerated_dilation_angle`` (deg), ``picard_tol``, ``picard_max_iter``,
        ``newton_tol`` and ``layer`` (``cells``, ``dt_initial``, ``dt_growth``, ``dt_max``,
        ``t_end``, s).

    Returns
    -------
    dict
        ``drum`` (:func:`drum_check`), ``layer`` (:func:`granseg.fem.evp_layer.compare`), the
        inputs and the wall time (s).
    """
    t0 = time.perf_counter()
    E = float(material["youngs_modulus"])
    nu = float(material["poisson_ratio"])
    psi = float(material["dilation_angle"])
    sol = fd.restore_drum(native_path, summary_path)
    R, _ = sol.problem.residual_and_jacobian(sol.u, sol.p, jacobian=False)
    restored_residual = sol.problem._norm(R, sol.params.omega * sol.params.radius)
    d = drum_check(sol, E, nu, psi, settings["exaggerated_modulus_factor"],
                   settings["exaggerated_dilation_angle"], picard_tol=settings["picard_tol"],
                   picard_max_iter=int(settings["picard_max_iter"]),
                   newton_tol=settings["newton_tol"],
                   progress=None if progress is None else progress.span(0.0, 0.5))
    d["restored_residual"] = restored_residual
    ls = settings["layer"]
    summ = json.loads(Path(summary_path).read_text())
    layer = layer_from_drum(summ, E, nu, cells=int(ls["cells"]))
    times = evp_layer.time_grid(ls["dt_initial"], ls["dt_growth"], ls["dt_max"], ls["t_end"])
    lay = evp_layer.compare(layer, times, progress=None if progress is None else progress.span(
        0.5, 1.0, "1-D layer"))
    report(progress, 1.0, "layer compared", force=True)
    return {"scene": "drum", "native": str(native_path), "summary": str(summary_path),
            "youngs_modulus_Pa": E, "poisson_ratio": nu, "dilation_angle_deg": psi,
            "shear_modulus_Pa": shear_modulus(E, nu), "bulk_modulus_Pa": bulk_modulus(E, nu),
            "settings": settings, "drum": d, "layer": lay,
            "wall_time_s": time.perf_counter() - t0}


def write_check(result: dict, path) -> Path:
    """The check as strict JSON (:func:`granseg.io.write_json`), atomically."""
    from .. import io as gio

    return gio.write_json(result, path, indent=1)
