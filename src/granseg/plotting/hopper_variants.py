"""Companion of Fig. 10 (:mod:`granseg.hopper_variants`): the discharged samples' ``x_i / x_f``
against ``M / M_total`` of every order variant, one panel per hopper, the paper's model and the
variant that best matches "large particles are discharged first" highlighted."""

from __future__ import annotations

import matplotlib.pyplot as plt
import matplotlib.ticker as mticker
import numpy as np

#: y ticks of the log x_i/x_f axis (the coarse set over more than a factor 4), those inside
#: the panel's range are shown
_TICKS = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5, 2.0, 3.0, 4.0, 6.0,
          10.0, 20.0)
_COARSE_TICKS = (0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0, 5.0, 10.0, 20.0)


def _label(r: dict) -> str:
    return (f"{r['variant']}: {r['first']} first (fines {r['fines_excess_mean_m']:.2f}, "
            f"coarse {r['coarse_excess_mean_m']:.2f})")


def figure_order_variants(rows, scenes, reference: str, best: dict, titles: dict | None = None):
    """One panel per scene of ``scenes``: every row's sample curve (``samples`` of
    :func:`granseg.hopper_variants.order_measures`, drawn as steps over each sample's
    ``M / M_total`` range, log ``x_i / x_f``) thin, the ``reference`` variant (the paper's
    model) thick black and ``best[scene]`` red dashed over it, tagged "best match" when its
    coarse excess leaves first and "closest to coarse first" when not. Each legend entry gives
    the variant, which excess leaves first and the excess-weighted mean ``M / M_total`` of
    each.

    Returns
    -------
    matplotlib.figure.Figure
    """
    n = len(scenes)
    fig, axes = plt.subplots(1, n, figsize=(6.2 * n, 4.4), layout="constrained", squeeze=False)
    for scene, ax in zip(scenes, axes[0], strict=True):
        mine = [r for r in rows if r["scene"] == scene]
        others = [r for r in mine if r["variant"] not in (reference, best.get(scene))]
        # the best match dashed over the paper's model, so both show where they coincide
        styles = ([(r, {"lw": 0.9, "alpha": 0.75, "color": f"C{k % 10}"})
                   for k, r in enumerate(others)]
                  + [(r, {"lw": 2.6, "color": "k"}) for r in mine if r["variant"] == reference]
                  + [(r, {"lw": 1.8, "color": "C3", "ls": "--"}) for r in mine
                     if r["variant"] == best.get(scene) and r["variant"] != reference])
        for r, st in styles:
            s = r["samples"]
            m0, m1, x = (np.asarray(s[k], float) for k in ("m_start", "m_end", "fines_ratio"))
            if not x.size:
                continue
            tag = (" [paper's model]" if r["variant"] == reference
                   else "" if r["variant"] != best.get(scene)
                   else " [best match]" if r["first"] == "coarse"
                   else " [closest to coarse first]")
            ax.stairs(x, np.r_[m0, m1[-1]], baseline=None, label=_label(r) + tag, **st)
        ax.axhline(1.0, color="0.5", lw=0.6, ls=":")
        ax.set_xlim(0.0, 1.0)
        # a ratio: enrichment and depletion by the same factor lie equally far from 1
        ax.set_yscale("log")
        lo, hi = ax.get_ylim()
        ticks = [t for t in (_TICKS if hi / lo < 4 else _COARSE_TICKS) if lo <= t <= hi] or [1.0]
        ax.yaxis.set_major_locator(mticker.FixedLocator(ticks))
        ax.yaxis.set_major_formatter(mticker.FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_locator(mticker.NullLocator())
        ax.set_xlabel("M / M_total")
        ax.set_ylabel("x_i / x_f (log scale)")
        ax.set_title((titles or {}).get(scene, scene), fontsize=9)
        ax.legend(fontsize=6, loc="best")
    return fig
