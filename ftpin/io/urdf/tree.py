"""Checks on the tree a URDF's joints make: links exist, one parent per link, exactly one
root, no cycles, every link reachable, and mimic joints that name other joints without a cycle.

Each check raises :class:`ftpin.errors.UrdfError` naming the joint at fault and its line.
"""

from __future__ import annotations

from collections.abc import Mapping

from ftpin.errors import short_list
from ftpin.io.urdf.model import UrdfJoint, UrdfLink
from ftpin.io.xml import XmlContext

__all__ = ["check_mimics", "check_tree", "find_cycle", "root_link"]


def check_tree(
    ctx: XmlContext,
    links: Mapping[str, UrdfLink],
    joints: Mapping[str, UrdfJoint],
    line: int | None,
) -> str:
    """Check that the joints make one tree over the links; return its root link.

    Args:
        ctx: The document's error context.
        links: The links by name.
        joints: The joints by name.
        line: The ``<robot>`` element's line (for a URDF with several roots).

    Raises:
        UrdfError: A joint names a missing link or the same link twice, a link is the child
            of two joints, there is not exactly one root link, or some joints form a cycle.
    """
    _check_links_exist(ctx, links, joints)
    root = root_link(ctx, links, joints, line)
    _check_reachable(ctx, links, joints, root)
    return root


def _check_links_exist(
    ctx: XmlContext, links: Mapping[str, UrdfLink], joints: Mapping[str, UrdfJoint]
) -> None:
    parent_of: dict[str, UrdfJoint] = {}
    for joint in joints.values():
        element = f"joint {joint.name!r}"
        for which, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ctx.fail(
                    f"{which} link {link!r} does not exist; links: {short_list(links)}",
                    element,
                    joint.line,
                )
        if joint.parent == joint.child:
            raise ctx.fail(
                f"parent and child are the same link {joint.child!r}; a joint connects two "
                "different links",
                element,
                joint.line,
            )
        if joint.child in parent_of:
            other = parent_of[joint.child]
            raise ctx.fail(
                f"link {joint.child!r} is already the child of joint {other.name!r} "
                f"(line {other.line}); a link can be the child of only one joint",
                element,
                joint.line,
            )
        parent_of[joint.child] = joint


def root_link(
    ctx: XmlContext,
    links: Mapping[str, UrdfLink],
    joints: Mapping[str, UrdfJoint],
    line: int | None,
) -> str:
    """The one link that is the child of no joint.

    Raises:
        UrdfError: There is no such link (the joints form a cycle) or there are several.
    """
    children = {j.child for j in joints.values()}
    roots = [name for name in links if name not in children]
    if len(roots) == 1:
        return roots[0]
    if not roots:
        cycle = find_cycle(joints, next(iter(links)))
        raise ctx.fail(
            "no root link: every link is the child of a joint, so the joints form a cycle "
            f"({' -> '.join(cycle)}); exactly one link must be the child of no joint",
            f"joint {cycle[0]!r}",
            joints[cycle[0]].line,
        )
    raise ctx.fail(
        f"{len(roots)} root links ({short_list(roots)}); a URDF needs exactly one link that "
        "is the child of no joint — connect the others with joints",
        "robot",
        line,
    )


def find_cycle(joints: Mapping[str, UrdfJoint], start: str) -> list[str]:
    """Joint names of a cycle reached by walking parents up from ``start``."""
    by_child = {j.child: j for j in joints.values()}
    seen: dict[str, int] = {}
    path: list[str] = []
    link = start
    while link in by_child and link not in seen:
        seen[link] = len(path)
        joint = by_child[link]
        path.append(joint.name)
        link = joint.parent
    cycle = path[seen[link] :] if link in seen else path
    return list(reversed(cycle))


def _check_reachable(
    ctx: XmlContext, links: Mapping[str, UrdfLink], joints: Mapping[str, UrdfJoint], root: str
) -> None:
    child_map: dict[str, list[str]] = {}
    for joint in joints.values():
        child_map.setdefault(joint.parent, []).append(joint.child)
    reached = {root}
    stack = [root]
    while stack:
        for child in child_map.get(stack.pop(), ()):
            if child not in reached:
                reached.add(child)
                stack.append(child)
    for name in links:
        if name not in reached:
            cycle = find_cycle(joints, name)
            raise ctx.fail(
                f"the joints {' -> '.join(cycle)} form a cycle not connected to the root link "
                f"{root!r}; a URDF must be a tree",
                f"joint {cycle[0]!r}",
                joints[cycle[0]].line,
            )


def check_mimics(ctx: XmlContext, joints: Mapping[str, UrdfJoint]) -> None:
    """Check every ``<mimic>``: it names another, existing joint, and mimics form no cycle.

    Two joints that mimic each other (or any longer loop ``a -> b -> ... -> a``) define no
    motion; urdfdom and Pinocchio would accept them silently.

    Raises:
        UrdfError: A mimic names the joint itself or a missing joint, or mimics form a cycle
            (all its joints named, the first one in document order at fault).
    """
    for joint in joints.values():
        if joint.mimic is None:
            continue
        if joint.mimic == joint.name:
            raise ctx.fail(
                "<mimic> names the joint itself; it must name another joint",
                f"joint {joint.name!r}",
                joint.line,
            )
        if joint.mimic not in joints:
            raise ctx.fail(
                f"<mimic> names joint {joint.mimic!r}, which does not exist; joints: "
                + short_list(joints),
                f"joint {joint.name!r}",
                joint.line,
            )
    done: set[str] = set()
    for start in joints:
        path: list[str] = []
        name: str | None = start
        while name is not None and name not in done and name not in path:
            path.append(name)
            name = joints[name].mimic
        if name is not None and name in path:
            cycle = path[path.index(name) :]
            order = list(joints)
            k = min(range(len(cycle)), key=lambda i: order.index(cycle[i]))
            cycle = cycle[k:] + cycle[:k]
            raise ctx.fail(
                f"the <mimic> elements form a cycle ({' -> '.join([*cycle, cycle[0]])}); a "
                "mimic joint must follow a joint that is not itself mimicking it",
                f"joint {cycle[0]!r}",
                joints[cycle[0]].line,
            )
        done.update(path)
