"""The workspace: one module reads the ATMD_* variables and knows the folders, one cache root for every cache."""
import ast
import re
from pathlib import Path

from atmd_mujoco import workspace

ROOT = Path(__file__).resolve().parents[1]
VARIABLE = re.compile(r"ATMD_[A-Z_]+")


def test_only_the_workspace_names_a_variable_or_a_cache_folder():
    """A variable's name as a whole string (what os.environ is asked for), or a cache folder, appears in no other
    module of the project: messages may say $ATMD_..., but only workspace.py reads one."""
    found = []
    for pkg in ("atmd_mujoco", "controllers"):
        for f in sorted((ROOT / pkg).rglob("*.py")):
            if f.name == "workspace.py":
                continue
            for node in ast.walk(ast.parse(f.read_text(encoding="utf-8"))):
                if isinstance(node, ast.Constant) and isinstance(node.value, str) and (
                        VARIABLE.fullmatch(node.value) or node.value in ("logs/cache", ".cache")):
                    found.append(f"{f.relative_to(ROOT)}:{node.lineno} {node.value!r}")
    assert not found, found
    assert set(workspace.VARIABLES) == {"ATMD_RECORDS_DIR", "ATMD_BUILDINGS_DIR", "ATMD_PARAMS_DIR",
                                        "ATMD_CONTROLLERS_DIR", "ATMD_PAPER_DIR", "ATMD_CACHE_DIR"}


def test_every_variable_is_in_the_docs_table():
    text = (ROOT / "docs" / "workspace.md").read_text()
    rows = set(re.findall(r"^\| `(ATMD_[A-Z_]+)` \|", text, re.M))
    assert rows == set(workspace.VARIABLES)


def test_one_cache_root(monkeypatch, tmp_path):
    """$ATMD_CACHE_DIR, else $XDG_CACHE_HOME/atmd_mujoco, else ~/.cache/atmd_mujoco; the bound's LPs and the
    compiled C both under it."""
    monkeypatch.delenv("ATMD_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert workspace.cache_root() == tmp_path / "home" / ".cache" / "atmd_mujoco"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert workspace.cache_dir("bound") == tmp_path / "xdg" / "atmd_mujoco" / "bound"
    monkeypatch.setenv("ATMD_CACHE_DIR", str(tmp_path / "c"))
    assert workspace.cache_dir("bound").parent == workspace.cache_dir("native").parent == tmp_path / "c"


def test_user_folders_are_read_when_asked(monkeypatch, tmp_path):
    monkeypatch.delenv("ATMD_BUILDINGS_DIR", raising=False)
    from atmd_mujoco.spec import building_dirs
    assert building_dirs() == [workspace.models_dir()]
    monkeypatch.setenv("ATMD_BUILDINGS_DIR", str(tmp_path))
    assert building_dirs() == [tmp_path, workspace.models_dir()]
    monkeypatch.setenv("ATMD_RECORDS_DIR", str(tmp_path))
    from atmd_mujoco.records import records_dir_candidates
    assert records_dir_candidates() == [tmp_path, workspace.packaged_records_dir()]
    monkeypatch.setenv("ATMD_PAPER_DIR", str(tmp_path))
    assert workspace.paper_dirs()[0] == tmp_path


def test_shipped_data_is_the_packages():
    """What ships is found in the installed packages' data, not by a checkout's layout."""
    import controllers
    assert (workspace.models_dir() / "pourzeynali_11story.yaml").is_file()
    assert (workspace.packaged_records_dir() / "kobe_1995_jma.txt").is_file()
    assert workspace.params_root() == Path(controllers.__file__).parent / "params"
