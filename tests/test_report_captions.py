"""Every report caption renders without a docutils error or warning.

A caption is a Jinja template (Snakemake fills in ``snakemake.config`` and the job's wildcards)
and then reStructuredText; ``snakemake --report`` only prints docutils' complaints, so a broken
caption would pass unseen. Here each caption is rendered for the full and the test
configuration and for every wildcard value it tests for, with docutils' halt level at
warnings, so a complaint fails the test.
"""

import re
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pytest
from docutils.core import publish_parts
from docutils.utils import SystemMessage

from granseg import config as gconfig

ROOT = Path(__file__).resolve().parents[1]
CAPTIONS = sorted((ROOT / "workflow" / "report").glob("*.rst"))
CONFIGS = {"full": gconfig.load(), "test": gconfig.load(ROOT / "config" / "test.yaml")}
# `snakemake.wildcards.fig == "08"`: each tested value is a case to render
WILDCARD_TEST = re.compile(r"snakemake\.wildcards\.(\w+)\s*==\s*[\"']([^\"']*)[\"']")


def render(text: str, cfg: dict, wildcards: dict) -> str:
    """The caption's HTML body as Snakemake makes it; a docutils warning raises."""
    env = jinja2.Environment(undefined=jinja2.StrictUndefined)
    snakemake = SimpleNamespace(config=cfg, wildcards=SimpleNamespace(**wildcards))
    rst = env.from_string(text).render(snakemake=snakemake)
    return publish_parts(rst, writer="html",
                         settings_overrides={"halt_level": 2, "report_level": 2,
                                             "warning_stream": False})["body"]


def cases():
    for path in CAPTIONS:
        tested = {}
        for name, value in WILDCARD_TEST.findall(path.read_text()):
            tested.setdefault(name, set()).add(value)
        variants = [{}] if not tested else [
            {name: v} for name, values in tested.items() for v in sorted(values) + ["other"]]
        for cfg in CONFIGS:
            for wc in variants:
                yield pytest.param(path, cfg, wc, id=f"{path.stem}-{cfg}-" + (
                    "-".join(f"{k}={v}" for k, v in wc.items()) or "plain"))


def test_there_are_captions():
    assert len(CAPTIONS) > 10


@pytest.mark.parametrize("path, cfg, wildcards", list(cases()))
def test_caption_renders_without_docutils_messages(path, cfg, wildcards):
    html = render(path.read_text(), CONFIGS[cfg], wildcards)
    assert html.strip()


def test_a_broken_caption_fails():
    """The check itself: an undefined substitution (the Fig. 10 caption's old ``|dF/dy|``)
    and a malformed list are refused."""
    with pytest.raises(SystemMessage, match="Undefined substitution"):
        render("the change |dF/dy| of the flux\n", {}, {})
    with pytest.raises(SystemMessage):
        render("- item\n  broken indent\n - next\n", {}, {})
    assert "|dF/dy|" in render("the change ``|dF/dy|`` of the flux\n", {}, {})
