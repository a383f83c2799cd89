"""Fuzz test of the URDF checker: seeded mutations of valid URDFs either load as an arm or
raise an ``FtpinError``; nothing else escapes and nothing crashes the interpreter.

Each mutated document is checked with ``check_urdf`` in this process (pure Python, cannot
crash) and, when it passes, loaded with ``ftpin.Arm.from_urdf`` in a pool of worker processes:
a segfault in Pinocchio breaks the pool and fails the test (naming the cases) instead of
killing pytest.
"""

from __future__ import annotations

import concurrent.futures
import copy
import multiprocessing
import random
import time
import warnings
import xml.etree.ElementTree as ET  # independent of lxml, which the checker uses

import pytest

import ftpin
from ftpin.errors import FtpinError
from ftpin.io.urdf.check import check_urdf

CASES = 2_000
SEED = 20261217

_INERTIAL = (
    '<inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="{m}"/>'
    '<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.05"/></inertial>'
)
_VISUAL = (
    '<visual><origin xyz="0 0 0.05"/><geometry><{shape}/></geometry>'
    '<material name="grey"/></visual>'
    '<collision><geometry><sphere radius="0.05"/></geometry></collision>'
)


def _joint(name: str, parent: str, child: str, jtype: str = "revolute", extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="{jtype}"><parent link="{parent}"/><child link="{child}"/>'
        f'<origin xyz="0 0 0.2" rpy="0 0.5 0"/><axis xyz="0 0 1"/>'
        f'<limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>'
        f'<dynamics damping="0.1" friction="0"/>{extra}</joint>'
    )


def _link(name: str, m: float, shape: str = 'box size="0.1 0.1 0.2"') -> str:
    return f'<link name="{name}">{_INERTIAL.format(m=m)}{_VISUAL.format(shape=shape)}</link>'


def _seeds() -> list[str]:
    """Small valid URDFs using most of the elements the checker knows."""
    material = '<material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>'
    chain = [
        '<robot name="chain">',
        material,
        '<link name="base"/>',
        _link("l1", 1.0),
        _link("l2", 0.8, 'cylinder radius="0.04" length="0.3"'),
        _link("l3", 0.5, 'sphere radius="0.05"'),
        '<link name="tool"/>',
        _joint("j1", "base", "l1"),
        _joint("j2", "l1", "l2"),
        _joint("j3", "l2", "l3", "continuous"),
        _joint("tool_joint", "l3", "tool", "fixed"),
        "</robot>",
    ]
    tree = [
        '<robot name="tree">',
        '<link name="base"/>',
        _link("a1", 1.0),
        _link("a2", 1.0),
        _link("b1", 1.0),
        _link("slide", 0.3),
        _joint("ja1", "base", "a1"),
        _joint("ja2", "a1", "a2"),
        _joint("jb1", "base", "b1", extra='<mimic joint="ja1" multiplier="-1" offset="0"/>'),
        _joint("js", "a2", "slide", "prismatic"),
        "</robot>",
    ]
    return ["\n".join(chain), "\n".join(tree)]


_EXTREMES = (
    "1e308",
    "-1e308",
    "1e309",
    "nan",
    "-inf",
    "5e-324",
    "0",
    "-0",
    "-1",
    "1" * 5_000,
    "",
    " ",
    "abc",
    "1 2",
    "1 2 3 4",
    "0 0 0",
    "${pi}",
    "1e-300 1e300 1",
    "1e308 1e308 1e308",
)
_NAMES = ("base", "l1", "l2", "a1", "j1", "ja1", "tool", "nope", "", "grey")
_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "ball", "")


def _mutate(root: ET.Element, rng: random.Random) -> None:
    """One random mutation of the tree under ``root`` (in place)."""
    elements = list(root.iter())
    parents = {c: p for p in elements for c in p}
    el = rng.choice(elements)
    op = rng.randrange(9)
    if op == 0 and el in parents:  # delete an element
        parents[el].remove(el)
    elif op == 1 and el in parents:  # duplicate an element next to itself
        parent = parents[el]
        parent.insert(list(parent).index(el), copy.deepcopy(el))
    elif op == 2:  # move an element under another element
        other = rng.choice(elements)
        if el in parents and el is not other and other not in list(el.iter()):
            parents[el].remove(el)
            other.append(el)
    elif op == 3 and el.attrib:  # delete an attribute
        del el.attrib[rng.choice(sorted(el.attrib))]
    elif op == 4:  # swap two attribute values
        other = rng.choice(elements)
        if el.attrib and other.attrib:
            a, b = rng.choice(sorted(el.attrib)), rng.choice(sorted(other.attrib))
            el.attrib[a], other.attrib[b] = other.attrib[b], el.attrib[a]
    elif op == 5 and el.attrib:  # a value replaced by an extreme
        el.attrib[rng.choice(sorted(el.attrib))] = rng.choice(_EXTREMES)
    elif op == 6:  # a name, link reference or joint type changed
        if "type" in el.attrib and rng.random() < 0.5:
            el.attrib["type"] = rng.choice(_TYPES)
        for key in ("name", "link", "joint"):
            if key in el.attrib:
                el.attrib[key] = rng.choice(_NAMES)
                break
    elif op == 7:  # swap two sibling elements
        kids = list(el)
        if len(kids) >= 2:
            i, j = rng.sample(range(len(kids)), 2)
            el[i], el[j] = kids[j], kids[i]
    else:  # an element renamed (tag) to another tag of the document
        el.tag = rng.choice(elements).tag


def _cases() -> list[str]:
    rng = random.Random(SEED)
    seeds = [ET.fromstring(s) for s in _seeds()]
    out = []
    for _ in range(CASES):
        root = copy.deepcopy(rng.choice(seeds))
        for _ in range(rng.randint(1, 3)):
            _mutate(root, rng)
        out.append(ET.tostring(root, encoding="unicode"))
    return out


def _load(xml: str) -> str:
    """Worker: ``"ok"``, ``"FtpinError"`` or the repr of any other exception."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ftpin.Arm.from_urdf(xml)
    except FtpinError:
        return "FtpinError"
    except Exception as exc:  # anything else is a bug the test reports
        return f"{type(exc).__name__}: {exc}"
    return "ok"


def test_fuzz_urdf_checker_never_crashes() -> None:
    start = time.process_time()
    cases = _cases()
    assert len(set(cases)) > CASES // 2  # the mutations really vary the documents
    passed: list[str] = []
    for xml in cases:
        try:
            check_urdf(xml)
        except FtpinError:
            continue
        except Exception as exc:  # every other exception fails the test
            pytest.fail(f"check_urdf raised {type(exc).__name__}: {exc}\n{xml[:2000]}")
        passed.append(xml)
    assert 0 < len(passed) < len(cases)  # both outcomes are exercised
    ctx = multiprocessing.get_context("spawn")  # no fork of a threaded pytest worker
    with concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=ctx) as pool:
        futures = {pool.submit(_load, xml): xml for xml in passed}
        bad: list[str] = []
        loaded = 0
        for fut in concurrent.futures.as_completed(futures):
            try:
                result = fut.result()
            except concurrent.futures.process.BrokenProcessPool:
                pytest.fail("a worker died (segfault?) loading one of the mutated URDFs")
            loaded += result == "ok"
            if result not in ("ok", "FtpinError"):
                bad.append(f"{result}\n{futures[fut][:1500]}")
    assert not bad, f"{len(bad)} cases raised a non-FtpinError; first:\n{bad[0]}"
    assert loaded > CASES // 10  # many mutants are still valid arms and are really built
    # this process's CPU time (the checks; the loads run in the pool): about 3 s of the test's
    # 20 s on the development machine, whatever else the machine is running
    assert time.process_time() - start < 60.0
