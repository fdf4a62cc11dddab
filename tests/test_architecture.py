"""The project's structure: no import cycle; a controller is one new file and a building one YAML, both found
from a user's folder ($ATMD_CONTROLLERS_DIR, $ATMD_BUILDINGS_DIR) without touching the project."""
import ast
import functools
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("atmd_mujoco", "controllers")


def project_modules() -> dict[str, Path]:
    mods = {}
    for pkg in PACKAGES:
        for f in sorted((ROOT / pkg).rglob("*.py")):
            parts = f.relative_to(ROOT).with_suffix("").parts
            mods[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return mods


@functools.cache
def parsed(path: Path) -> ast.Module:
    """A module's syntax tree, parsed once for every rule that reads it."""
    return ast.parse(path.read_text(encoding="utf-8"))


def imported(name: str, path: Path, mods: dict, tree: ast.AST | None = None) -> set[str]:
    """Every project module `name` imports, at the top or inside a function (of `tree`, when given: a part of it)."""
    pkg = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(tree or parsed(path)):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = pkg
            for _ in range(max(node.level - 1, 0)):
                base = base.rpartition(".")[0]
            mod = (f"{base}.{node.module}" if node.module else base) if node.level else node.module
            out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
    return {m for m in out if m in mods and m != name}


def test_no_import_cycle():
    mods = project_modules()
    graph = {m: imported(m, p, mods) for m, p in mods.items()}
    state: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(m, path):
        state[m] = 1
        for n in graph[m]:
            assert state.get(n) != 1, "import cycle: " + " -> ".join(path + [n])
            if n not in state:
                visit(n, path + [n])
        state[m] = 2
    for m in graph:
        if m not in state:
            visit(m, [m])
    assert "atmd_mujoco.spec" in graph["atmd_mujoco.sim"] and len(graph) > 30  # the walk saw the project


@functools.cache
def external(path: Path) -> frozenset[str]:
    """The top-level packages outside the project that a module imports, at the top or inside a function."""
    out = set()
    for node in ast.walk(parsed(path)):
        if isinstance(node, ast.Import):
            out |= {a.name.partition(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.partition(".")[0])
    return frozenset(out - set(PACKAGES))


def top_level_imported(name: str, path: Path, mods: dict) -> set[str]:
    """The project modules `name` imports in its body (not inside a function)."""
    body = ast.Module(body=[n for n in parsed(path).body
                            if not isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))],
                      type_ignores=[])
    return imported(name, path, mods, body)


# modules that are a library and a command at once: only their top-level imports count for the layers (named here,
# so that splitting them is the way to take them off the list)
COMMAND_INSIDE = {
    "atmd_mujoco.remote": "the transport of controllers.remote, and the reference client's command (its main() "
                          "imports the command line's plumbing and the bridge benchmark inside functions)",
}


@functools.cache
def _imports(name: str, path: Path, top_level_only: bool) -> frozenset[str]:
    """imported() or top_level_imported() of one module, worked out once (reach() asks for every module's, for
    every module it starts from)."""
    mods = project_modules()
    return frozenset(top_level_imported(name, path, mods) if top_level_only else imported(name, path, mods))


def reach(mods: dict, start: str) -> set[str]:
    """Every project module `start` imports, directly or through others."""
    graph = {m: _imports(m, p, m in COMMAND_INSIDE and m != start) for m, p in mods.items()}
    seen, todo = set(), [start]
    while todo:
        for n in graph[todo.pop()] - seen:
            seen.add(n)
            todo.append(n)
    return seen


ENGINE = {"mujoco", "dm_control", "rerun"}  # the simulator and its viewers
COMMANDS = {f"atmd_mujoco.{c}" for c in ("run", "study", "ida", "bench", "tune", "tune_mpc", "train", "paper", "publish",
                                         "opensees", "cli")}
# who may not import what, directly or through other modules: (modules, project modules, outside packages)
LAYERS = [
    # a controller sees only what a real controller would see: the nominal model and its sensors, never the engine
    ("controllers", {"atmd_mujoco.sim", "atmd_mujoco.physics", "atmd_mujoco.case"} | COMMANDS, ENGINE),
    # the physics and its metrics are pure numpy/scipy: checked against MuJoCo, never built on it
    ("atmd_mujoco.metrics", {"atmd_mujoco.sim", "atmd_mujoco.physics"} | COMMANDS, ENGINE),
    ("atmd_mujoco.structure", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.statespace", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.spec", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.records", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.histories", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.results", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    ("atmd_mujoco.device", {"atmd_mujoco.sim"} | COMMANDS, ENGINE),
    # the library never imports a command (the commands import the library); cli imports none at the top
    ("atmd_mujoco.sim", COMMANDS, set()),
    ("atmd_mujoco.case", COMMANDS, set()),
]


def test_layers():
    """Which package may import which: a rule above broken by any import, at the top or inside a function, direct or
    through other modules, fails here with the path that breaks it."""
    mods = project_modules()
    for prefix, banned, outside in LAYERS:
        group = [m for m in mods if m == prefix or m.startswith(prefix + ".")]
        assert group, prefix
        for m in group:
            closure = reach(mods, m) | {m}
            assert not closure & banned, f"{m} imports {sorted(closure & banned)}"
            engine = sorted(f"{n} imports {sorted(external(mods[n]) & outside)}" for n in closure
                            if external(mods[n]) & outside)
            assert not engine, f"{m} reaches the engine: {engine}"
    # the rules see real imports: the simulator does import MuJoCo, and through it the specs
    assert "mujoco" in external(mods["atmd_mujoco.sim"]) and "atmd_mujoco.spec" in reach(mods, "atmd_mujoco.sim")


USER_CONTROLLER = '''
"""A user's controller: roof velocity feedback, in one file."""
from controllers.base import register


class Damping:
    name = "user-damping"
    sensors = ("roof_velocity",)

    def reset(self, context):
        self.gain = context.force_limit_N / 0.1  # N per m/s: the full force at 10 cm/s

    def update(self, y):
        return self.gain * y[0]


register("user-damping", Damping, "a user's roof velocity feedback")
'''

USER_BUILDING = """name: user_two_story
floor_mass_kg: [2.0e+5, 1.5e+5]
story_stiffness_N_per_m: [3.0e+8, 2.0e+8]
story_height_m: 3.5
dampers:
  - {name: tmd, floor: 2, active: true, mass_ratio: 0.02}
"""


@pytest.mark.slow
def test_a_controller_and_a_building_from_a_users_folder(tmp_path, records_dir):
    (tmp_path / "ctl").mkdir()
    (tmp_path / "ctl" / "user_damping.py").write_text(USER_CONTROLLER)
    (tmp_path / "bld").mkdir()
    (tmp_path / "bld" / "user_two_story.yaml").write_text(USER_BUILDING)
    env = {"ATMD_CONTROLLERS_DIR": str(tmp_path / "ctl"), "ATMD_BUILDINGS_DIR": str(tmp_path / "bld"),
           "ATMD_RECORDS_DIR": str(records_dir), "ATMD_CACHE_DIR": str(tmp_path / "cache"), "PATH": "/usr/bin:/bin"}
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "atmd_mujoco.run", "--quake", "elcentro", "--building", "user_two_story",
           "--controller", "passive", "--controller", "user-damping", "--controller", "lqr", "--duration", "10",
           "--out", str(out), "--json"]
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    import json
    summary = json.loads((out / "summary.json").read_text())
    assert summary["building"] == "user_two_story"
    runs = {r["controller"]: r for r in summary["runs"]}
    assert len(runs["user-damping"]["peak_displacement_m"]) == 2
    assert 0 < runs["user-damping"]["peak_control_force_N"] <= runs["user-damping"]["force_limit_N"]
    assert runs["user-damping"]["peak_displacement_m"] != runs["passive"]["peak_displacement_m"]
    assert runs["user-damping"]["crossval_max_rel_error"] < 1e-6
    assert np.isfinite(runs["lqr"]["peak_control_force_N"])


# library modules that also have a command of their own: the MJCF writer (a maintainer's regeneration) and the
# bridge's protocol (its reference client); every other command is a command only
LIBRARY_WITH_A_COMMAND = {"atmd_mujoco.mjcf", "atmd_mujoco.remote"}


def test_no_command_imports_another():
    """The commands are peers: each imports the library and the command line's plumbing (cli.py), never another
    command, at the top or inside a function."""
    from atmd_mujoco.cli import COMMANDS as ATMD_COMMANDS
    mods = project_modules()
    commands = {module for module, _ in ATMD_COMMANDS.values()}
    assert commands <= set(mods)
    edges = {(c, n) for c in commands for n in imported(c, mods[c], mods) & commands}
    assert edges == set(), "a command imports another: move what they share into a library module"
    assert all("atmd_mujoco.cli" in imported(c, mods[c], mods) for c in commands - {"atmd_mujoco.mjcf"})
    assert "atmd_mujoco.run" not in set().union(*(imported(m, p, mods) for m, p in mods.items()))


def test_the_library_imports_no_command():
    """A module that is not a command never reaches one, directly or through others: what two commands share is
    library (studies.py, paper_comparison.py, pages.py), and the commands sit on top of it."""
    from atmd_mujoco.cli import COMMANDS as ATMD_COMMANDS
    mods = project_modules()
    commands = {module for module, _ in ATMD_COMMANDS.values()} - LIBRARY_WITH_A_COMMAND
    library = set(mods) - commands - {"atmd_mujoco.cli"}
    assert {"atmd_mujoco.studies", "atmd_mujoco.sim", "controllers.base"} <= library
    reached = {m: sorted(reach(mods, m) & commands) for m in library}
    assert {m: r for m, r in reached.items() if r} == {}


def test_atmd_lists_every_command_and_dispatches_to_it(capsys):
    """`atmd --help` names every `python -m atmd_mujoco.X` command (each module with a main and a __main__ block),
    and `atmd X ARGS` is that command's main(ARGS)."""
    from atmd_mujoco import cli
    commands = {f.stem for f in (ROOT / "atmd_mujoco").glob("*.py")
                if "\ndef main(" in (text := f.read_text()) and '__name__ == "__main__"' in text} - {"cli"}
    assert {module.rpartition(".")[2] for module, _ in cli.COMMANDS.values()} == commands
    assert cli.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(f"  {name} " in out for name in cli.COMMANDS)
    assert cli.main(["nope"]) == 2 and "unknown command 'nope'" in capsys.readouterr().err
    assert cli.main([]) == 2
    with pytest.raises(SystemExit) as exc:  # argparse's --help
        cli.main(["run", "--help"])
    assert exc.value.code == 0
    assert "--quake" in capsys.readouterr().out
    assert cli.main(["run", "--quake", "lomaprieta"]) == 2
    assert "unknown record 'lomaprieta'" in capsys.readouterr().err


def test_the_atmd_console_script_is_declared():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts["atmd"] == "atmd_mujoco.cli:main"


@pytest.mark.slow  # mkdocs builds the whole site
def test_the_docs_site_builds_strictly(tmp_path):
    """`mkdocs build --strict` (the `docs` extra): every page in the nav exists, every link between pages resolves,
    and the API reference renders from the docstrings."""
    pytest.importorskip("mkdocs", reason="the docs extra: pip install -e '.[docs]'")
    pytest.importorskip("material", reason="the docs extra: pip install -e '.[docs]'")
    pytest.importorskip("mkdocstrings_handlers.python", reason="the docs extra: pip install -e '.[docs]'")
    res = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(tmp_path / "site")],
                         cwd=ROOT, capture_output=True, text=True, timeout=600, env={**__import__("os").environ,
                                                                                     "NO_MKDOCS_2_WARNING": "1"})
    assert res.returncode == 0, res.stderr[-3000:]
    api = (tmp_path / "site" / "api" / "model" / "index.html").read_text()
    assert "packaged_records_dir" in api  # a docstring rendered, not only the page's title


def test_the_front_page_is_short():
    """The README is the front page (what it is, the commands, reading the table, adding a controller and a
    building, links): at most 150 lines, each within 120 columns; the rest is the docs site."""
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 150, len(lines)
    assert max(map(len, lines)) <= 120, max(lines, key=len)
