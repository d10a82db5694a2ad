"""Code-tracked caching: which granseg modules a workflow script runs, and when its hash changes.

Unit tests run granseg.provenance on a small package written to a temporary directory; the
workflow test edits a temporary copy of the granseg sources (first on PYTHONPATH) under a
temporary copy of the workflow and checks what a dry run plans after each edit.
"""

import ast
import re
import shutil
import textwrap
from pathlib import Path

import pytest
from test_workflow import MICRO, ROOT, planned, snakemake, workdir, write_config  # noqa: F401

from granseg import provenance

SCRIPTS = ROOT / "workflow" / "scripts"

# pkg.b is imported two levels down (script -> pkg.a -> pkg.b -> pkg.sub.c); pkg.lazy inside a
# function; pkg.unused and pkg.sub.d by nobody.
TREE = {
    "script.py": '''
        """A workflow script."""
        import json

        from pkg import a
        from pkg.sub.c import VALUE
        ''',
    "pkg/__init__.py": '"""The package."""\n',
    "pkg/a.py": '''
        """Module a."""
        from . import b


        def f():
            from .lazy import z
            return z
        ''',
    "pkg/b.py": '''
        """Module b."""
        from .sub import c

        NAME = "b"


        def twice(x):
            """Twice x."""
            return 2 * x  # doubled
        ''',
    "pkg/lazy.py": "z = 0\n",
    "pkg/sub/__init__.py": "",
    "pkg/sub/c.py": '''
        from ..errors import Problem

        VALUE = 1
        ''',
    "pkg/sub/d.py": "from .. import unused\n",
    "pkg/errors.py": "class Problem(Exception):\n    pass\n",
    "pkg/unused.py": "X = 1\n",
}


@pytest.fixture
def tree(tmp_path):
    for name, text in TREE.items():
        path = tmp_path / "tree" / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(textwrap.dedent(text).lstrip("\n"))
    return tmp_path / "tree"


def hash_of(tree):
    return provenance.code_hash(tree / "script.py", tree / "pkg")


def edit(path: Path, old: str, new: str):
    text = path.read_text()
    assert text.count(old) == 1, (path, old)
    path.write_text(text.replace(old, new))


def test_the_imported_modules_are_found_transitively_and_only_they(tree):
    found = provenance.code_modules(tree / "script.py", tree / "pkg")
    assert set(found) == {"pkg", "pkg.a", "pkg.b", "pkg.lazy", "pkg.sub", "pkg.sub.c",
                          "pkg.errors"}
    assert found["pkg.sub"] == (tree / "pkg/sub/__init__.py").resolve()
    assert found["pkg.b"] == (tree / "pkg/b.py").resolve()


def test_a_semantic_edit_changes_the_hash(tree):
    before = hash_of(tree)
    # two levels down, a constant, a string that is not a docstring, and a module only a
    # function imports
    for path, old, new in (("pkg/sub/c.py", "VALUE = 1", "VALUE = 2"),
                           ("pkg/b.py", "2 * x", "x * 2"),
                           ("pkg/b.py", 'NAME = "b"', 'NAME = "B"'),
                           ("pkg/lazy.py", "z = 0", "z = 0.0"),
                           ("pkg/errors.py", "pass", "code = 1"),
                           ("script.py", "import json", "import csv")):
        edit(tree / path, old, new)
        after = hash_of(tree)
        assert after != before, (path, new)
        before = after


def test_comments_docstrings_and_layout_leave_the_hash_alone(tree):
    before = hash_of(tree)
    edit(tree / "pkg/b.py", "# doubled", "# twice, in a comment that says why")
    edit(tree / "pkg/b.py", '"""Twice x."""', '"""Twice ``x``.\n\n    Longer now.\n    """')
    edit(tree / "pkg/b.py", '"""Module b."""', "'''Module b, documented.'''\n# a comment")
    edit(tree / "pkg/sub/c.py", "VALUE = 1", "VALUE = (\n    1\n)\n\n\n")
    edit(tree / "script.py", '"""A workflow script."""', '"""A workflow script, edited."""')
    assert hash_of(tree) == before
    # a docstring that was a function's whole body: still a no-op
    edit(tree / "pkg/errors.py", "pass", '"""A problem."""')
    assert hash_of(tree) == before


def test_a_module_that_reads_its_docstring_keeps_it_in_the_hash(tree):
    edit(tree / "pkg/b.py", 'NAME = "b"', "NAME = __doc__")
    before = hash_of(tree)
    edit(tree / "pkg/b.py", '"""Module b."""', '"""Module B."""')
    assert hash_of(tree) != before


def test_modules_nobody_imports_do_not_count(tree):
    before = hash_of(tree)
    (tree / "pkg/unused.py").write_text("X = 2\n")
    (tree / "pkg/sub/d.py").write_text("Y = 3\n")
    (tree / "pkg/new.py").write_text("Z = 4\n")
    assert hash_of(tree) == before


def test_the_hash_does_not_depend_on_where_the_checkout_is(tree, tmp_path):
    moved = shutil.copytree(tree, tmp_path / "elsewhere" / "tree")
    assert hash_of(moved) == hash_of(tree)


def test_star_and_relative_parent_imports(tree):
    (tree / "pkg/sub/c.py").write_text("from .. import *\nfrom ..sub import d\n")
    found = provenance.code_modules(tree / "script.py", tree / "pkg")
    # the star import counts every module directly in pkg, d is now imported too
    assert {"pkg.unused", "pkg.errors", "pkg.lazy", "pkg.sub.d"} <= set(found)


def modules(script):
    return set(provenance.code_modules(SCRIPTS / script))


def test_the_lists_the_rules_used_to_keep_by_hand_missed_these():
    # the drum solve runs fem.newton (the shared Newton driver and sparse solve) through
    # fem.forms, and no longer the axisymmetric forms; metadata writes every attribute
    assert {"granseg.fem.newton", "granseg.fem.forms", "granseg.metadata"} <= modules(
        "solve_flow.py")
    assert "granseg.fem.axisym" not in modules("solve_flow.py")
    assert "granseg.fem.newton" in modules("solve_hopper_flow.py")
    assert "granseg.fem.hopper" not in modules("solve_flow.py")
    assert "granseg.hopper_ads" in modules("calibrate_percolation_length.py")
    assert "granseg.hopper_ads" not in modules("plot_figure_09.py")  # it plots a JSON only
    assert "granseg.fem.drum" not in modules("solve_hopper_flow.py")


def test_every_module_of_the_ads_and_hopper_ads_packages_is_tracked():
    package = provenance.PACKAGE_DIR
    names = {f"granseg.{sub}.{p.stem}" for sub in ("ads", "hopper_ads")
             for p in (package / sub).glob("*.py") if p.name != "__init__.py"}
    ads = {n for n in names if n.startswith("granseg.ads.")}
    assert {"granseg.ads.problem", "granseg.ads.lax_wendroff", "granseg.ads.fv_kernels",
            "granseg.hopper_ads.order"} <= names
    assert ads <= modules("solve_segregation.py")
    assert names <= modules("run_hopper_ads.py")


def test_the_package_imports_nothing_static_analysis_cannot_see():
    package = provenance.PACKAGE_DIR
    data = [p for p in package.rglob("*") if p.is_file() and p.suffix != ".py"
            and "__pycache__" not in p.parts]
    assert data == [], "data files in the package: code_hash does not see them"
    for path in package.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call):
                name = getattr(node.func, "attr", getattr(node.func, "id", None))
                assert name not in ("import_module", "__import__"), path


def rule_blocks():
    """(rule name, parent of a `use rule` or None, block text) of every rule."""
    for path in sorted((ROOT / "workflow" / "rules").glob("*.smk")):
        text = path.read_text()
        heads = list(re.finditer(r"^(?:use rule (\w+) as (\w+) with|rule (\w+)):", text, re.M))
        for head, nxt in zip(heads, heads[1:] + [None], strict=False):
            body = text[head.end(): nxt.start() if nxt else len(text)]
            body = re.split(r"^(?=\S)", body, maxsplit=1, flags=re.M)[0]  # to the next def
            yield head[2] or head[3], head[1], body


def test_every_rule_with_a_script_passes_the_hash_of_that_script():
    scripts, blocks = {}, list(rule_blocks())
    for name, _, block in blocks:
        m = re.search(r'^    script:\s*"\.\./scripts/(\w+\.py)"', block, re.M)
        if m:
            scripts[name] = m[1]
    assert len(scripts) > 40
    for name, parent, block in blocks:
        assert "package_code" not in block
        codes = re.findall(r'^        code=script_code\("(\w+\.py)"\),$', block, re.M)
        if parent is not None and "    params:" not in block:
            continue  # `use rule ... with` keeps the parent's params
        script = scripts[parent or name]
        assert codes == [script], f"rule {name}: params code must be script_code({script!r})"
        assert (SCRIPTS / script).is_file()


def test_a_code_edit_reruns_the_jobs_that_import_it_and_only_them(workdir):  # noqa: F811
    """A three-job DAG (lens flow field, one ADS run, Fig. 6) run on a copy of the sources."""
    pytest.importorskip("granseg.ads")
    src = workdir / "src"
    shutil.copytree(ROOT / "src" / "granseg", src / "granseg",
                    ignore=shutil.ignore_patterns("__pycache__"))
    env = {"PYTHONPATH": str(src)}
    solver, other = src / "granseg/ads/steady.py", src / "granseg/fem/hopper/solve.py"
    jobs = {"generate_flow_field.py", "solve_segregation.py", "plot_figure_06.py"}
    importers = {s for s in jobs if "granseg.ads.steady" in modules(s)}
    assert importers == {"solve_segregation.py"}
    assert not any("granseg.fem.hopper" in modules(s) for s in jobs)

    micro = write_config(workdir, "micro.yaml", MICRO)
    target = "results/figures/fig06.png"
    snakemake(workdir, "-c1", target, "--configfile", micro, env=env)
    assert planned(workdir, target, "--configfile", micro, env=env) == {}

    # documenting the solver, or changing code no job here runs, plans nothing
    text = solver.read_text()
    assert ast.get_docstring(ast.parse(text))
    solver.write_text(text.replace('"""', '"""Edited. ', 1) + "# a comment\n")
    other.write_text(other.read_text() + "_EDITED = 1\n")
    assert planned(workdir, target, "--configfile", micro, env=env) == {}

    # a change to what the solver does reruns the ADS run and the figure, not the flow field
    solver.write_text(solver.read_text() + "_EDITED = 1\n")
    out = snakemake(workdir, "-n", target, "--configfile", micro, env=env).stdout
    assert "Params have changed" in out
    assert planned(workdir, target, "--configfile", micro, env=env) == {
        "solve_segregation": 1, "plot_figure_06": 1}
    # the run record carries the hash the run was made with
    record = (workdir / "results/drum/segregation/D16.1_S0.29/concentration.yaml").read_text()
    assert re.search(r"^  code: [0-9a-f]{64}$", record, re.M)
