"""The URDF templates ship inside the wheel (and an editable install finds them).

Builds the wheel from a snapshot of the source tree, installs it with ``--no-deps`` into a
fresh venv, and emits a URDF from the installed package, run from a folder where the source
tree is not importable and with ``PYTHONPATH`` removed.

The nested venv must see the packages of the environment running the tests (numpy,
Pinocchio, ...) -- a venv, a conda-style environment or the base interpreter alike. A venv's
``system_site_packages`` would show the *base* interpreter's packages instead (a venv built
from inside a venv is based on the base interpreter), so the nested venv gets a ``.pth``
hook that adds the outer environment's site directories with :func:`site.addsitedir` (which
also runs their ``.pth`` files, as Pinocchio's cmeel layout needs) and then drops any outer
path entry that holds an ``ftpin`` package, so only the freshly installed ftpin is found.
About 20-40 s; deselect with ``-k "not wheel"`` when iterating.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import pytest

from ftpin.io.urdf.emit import TEMPLATE_FILES

ROOT = Path(__file__).resolve().parents[1]

_PROBE = r"""
import sys, ftpin, ftpin.io.urdf.emit as emit
import pinocchio as pin
from ftpin.dh import DHTable
folder = emit.templates_dir()
t = DHTable.standard(alpha=[90, 0], a=[0, 1], theta=[0, 30], d=[0.5, 0], degrees=True)
model = pin.buildModelFromXML(emit.from_dh(t))
assert model.existFrame("tool") and model.nq == 2
print(ftpin.__file__)
print(folder)
"""


def _snapshot(dst: Path) -> Path:
    src = dst / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "ftpin", src / "ftpin", ignore=ignore)
    shutil.copytree(ROOT / "urdf_templates", src / "urdf_templates", ignore=ignore)
    return src


# the child processes must not see the source tree through PYTHONPATH (the way the tests are
# run from a worktree), nor another interpreter's home
_ENV = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}


_HOOK = """\"\"\"tests/test_wheel.py: the outer environment's packages, not its ftpin.\"\"\"
import os
import site
import sys

_before = set(sys.path)
for _d in {dirs!r}:
    site.addsitedir(_d)
sys.path[:] = [
    p for p in sys.path
    if p in _before or not os.path.isfile(os.path.join(p, "ftpin", "__init__.py"))
]
"""


def _outer_site_dirs() -> list[str]:
    """The site directories of the interpreter running the tests (venv, conda or base)."""
    dirs = list(site.getsitepackages())
    if site.ENABLE_USER_SITE:
        dirs.append(site.getusersitepackages())
    dirs += [p for p in sys.path if Path(p).name in ("site-packages", "dist-packages")]
    return [d for d in dict.fromkeys(dirs) if Path(d).is_dir()]


def _venv(path: Path) -> Path:
    venv.EnvBuilder(system_site_packages=False, with_pip=True).create(path)
    py = path / "bin" / "python"
    purelib = subprocess.run(
        [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
        env=_ENV,
    ).stdout.strip()
    (Path(purelib) / "_ftpin_test_outer_env.py").write_text(_HOOK.format(dirs=_outer_site_dirs()))
    (Path(purelib) / "_ftpin_test_outer_env.pth").write_text("import _ftpin_test_outer_env\n")
    return py


def _run(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    r = subprocess.run(
        cmd, cwd=cwd, capture_output=True, text=True, check=False, timeout=300, env=_ENV
    )
    assert r.returncode == 0, f"{cmd} failed:\n{r.stdout}\n{r.stderr}"
    return r


def test_every_package_is_listed_in_pyproject() -> None:
    tomllib = pytest.importorskip("tomllib")  # Python >= 3.11
    with open(ROOT / "pyproject.toml", "rb") as fh:
        listed = set(tomllib.load(fh)["tool"]["setuptools"]["packages"])
    found = {
        ".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "ftpin").rglob("__init__.py")
    }
    assert found - listed == set(), "add these packages to [tool.setuptools] packages"
    assert "ftpin.urdf_templates" in listed


def test_wheel_ships_templates(tmp_path: Path) -> None:
    src = _snapshot(tmp_path)
    dist = tmp_path / "dist"
    _run(
        [sys.executable, "-m", "pip", "wheel", str(src), "--no-deps", "-q", "-w", str(dist)],
        tmp_path,
    )
    wheels = list(dist.glob("ftpin-*.whl"))
    assert len(wheels) == 1
    names = set(zipfile.ZipFile(wheels[0]).namelist())
    assert {f"ftpin/urdf_templates/{f}" for f in TEMPLATE_FILES} <= names
    # the license travels in the wheel's metadata (setuptools' default license-file globs)
    assert any(n.split("/")[0].endswith(".dist-info") and n.endswith("LICENSE") for n in names)
    py = _venv(tmp_path / "venv")
    _run(
        [str(py), "-m", "pip", "install", "-q", "--no-deps", "--no-index", str(wheels[0])], tmp_path
    )
    out = _run([str(py), "-c", _PROBE], tmp_path).stdout.split("\n")
    site = tmp_path / "venv" / "lib"
    assert Path(out[0]).is_relative_to(site), out  # the installed package, not the source
    assert Path(out[1]).is_relative_to(site) and out[1].endswith("urdf_templates"), out


def test_editable_install_finds_templates(tmp_path: Path) -> None:
    src = _snapshot(tmp_path)
    py = _venv(tmp_path / "venv")
    _run([str(py), "-m", "pip", "install", "-q", "--no-deps", "-e", str(src)], tmp_path)
    out = _run([str(py), "-c", _PROBE], tmp_path).stdout.split("\n")
    assert Path(out[0]) == src / "ftpin" / "__init__.py", out
    assert Path(out[1]) == src / "urdf_templates", out
