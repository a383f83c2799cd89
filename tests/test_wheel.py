"""The URDF templates ship inside the wheel (and an editable install finds them).

Builds the wheel from a snapshot of the source tree, installs it with ``--no-deps`` into a
fresh venv that sees the system site-packages (for numpy, Pinocchio, ...), and emits a URDF
from the installed package, run from a folder where the source tree is not importable.
About 10-20 s; deselect with ``-k "not wheel"`` when iterating.
"""

from __future__ import annotations

import shutil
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
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "ftpin", src / "ftpin", ignore=ignore)
    shutil.copytree(ROOT / "urdf_templates", src / "urdf_templates", ignore=ignore)
    return src


def _venv(path: Path) -> Path:
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(path)
    return path / "bin" / "python"


def _run(cmd: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, check=False, timeout=300)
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
