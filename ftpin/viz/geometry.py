"""Triangle meshes and frames for the failure overlays: rings, arrows, padlocks, ellipsoids.

MeshCat has no arrow, torus or capsule primitive, and its cylinder points along +Y (a
MeshCat limitation); every overlay here is therefore built as an explicit triangle mesh in
numpy, in its own frame with the symmetry axis along +Z, and placed with an ordinary
homogeneous transform. Lengths are in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ftpin.dh import trans_x, trans_z
from ftpin.errors import FtpinError

__all__ = [
    "Palette",
    "TriMesh",
    "arrow",
    "box",
    "box_corners",
    "capsule",
    "cone",
    "cylinder",
    "ellipsoid_axes",
    "frame_from_z",
    "merge",
    "padlock",
    "swing_arrow",
    "torus",
    "transform",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Palette:
    """Colours of a failure view, as ``0xRRGGBB`` integers.

    The failure colours are saturated and far from the grey/white of robot meshes, the
    blue-grey MeshCat background and each other, so they can be found in a screenshot.

    Attributes:
        locked: Locked (braked) joints: red.
        free: Free-swinging (passive) joints: amber.
        working: Working joints and recoloured healthy links: neutral grey.
        velocity_before: Manipulability ellipsoid of the intact arm: blue.
        velocity_after: Manipulability ellipsoid after the failure: purple.
        acceleration_before: Dynamic (J H^-1) ellipsoid of the intact arm: teal.
        acceleration_after: Dynamic ellipsoid after the failure: dark magenta.
        tool: Tool-point marker: black.
        floor: Floor grid lines: dark grey-green.
    """

    locked: int = 0xD62020
    free: int = 0xFFA000
    working: int = 0x8C8C8C
    velocity_before: int = 0x1F77FF
    velocity_after: int = 0x8E44AD
    acceleration_before: int = 0x138D75
    acceleration_after: int = 0xA0306E
    tool: int = 0x202020
    floor: int = 0x55704B

    @staticmethod
    def rgb(colour: int) -> tuple[int, int, int]:
        """``0xRRGGBB`` as an (r, g, b) tuple of 0..255."""
        return (colour >> 16) & 0xFF, (colour >> 8) & 0xFF, colour & 0xFF

    @staticmethod
    def css(colour: int) -> str:
        """``0xRRGGBB`` as a CSS colour ``#rrggbb``."""
        return f"#{colour:06x}"


@dataclass(frozen=True)
class TriMesh:
    """An indexed triangle mesh.

    Attributes:
        vertices: ``(V, 3)`` vertex positions [m].
        faces: ``(F, 3)`` vertex indices, counter-clockwise seen from outside.
    """

    vertices: FloatArray
    faces: NDArray[np.intp]


def merge(*meshes: TriMesh) -> TriMesh:
    """One mesh holding all the given meshes."""
    offsets = np.cumsum([0, *(len(m.vertices) for m in meshes)])
    faces = np.vstack([m.faces + o for m, o in zip(meshes, offsets, strict=False)])
    return TriMesh(np.vstack([m.vertices for m in meshes]), faces.astype(np.intp))


def transform(mesh: TriMesh, T: ArrayLike) -> TriMesh:
    """The mesh with its vertices moved by the 4x4 homogeneous transform ``T``."""
    M = np.asarray(T, dtype=float)
    v = mesh.vertices @ M[:3, :3].T + M[:3, 3]
    return TriMesh(v, mesh.faces)


def frame_from_z(axis: ArrayLike, origin: ArrayLike = (0.0, 0.0, 0.0)) -> FloatArray:
    """A 4x4 transform whose +Z axis is the unit vector along ``axis``, at ``origin``.

    Raises:
        FtpinError: ``axis`` is (numerically) zero or not finite.
    """
    z = np.asarray(axis, dtype=float)
    norm = float(np.linalg.norm(z))
    if not norm > 1e-12 or not np.isfinite(norm) or z.shape != (3,):
        raise FtpinError(f"axis {z} has no direction; give a non-zero 3-vector")
    z = z / norm
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, y, z
    T[:3, 3] = np.asarray(origin, dtype=float)
    return T


def _circle(radius: float, z: float, segments: int) -> FloatArray:
    """``segments`` points of the circle of ``radius`` around +Z at height ``z``, ``(k, 3)``."""
    t = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    return np.stack([radius * np.cos(t), radius * np.sin(t), np.full_like(t, z)], axis=1)


def _fan(centre: ArrayLike, ring: FloatArray, *, flip: bool = False) -> TriMesh:
    """Triangles from ``centre`` to every edge of the closed polygon ``ring`` ``(k, 3)``,
    counter-clockwise about +Z (clockwise with ``flip``)."""
    idx = np.arange(len(ring))
    f = np.stack([np.zeros_like(idx), 1 + idx, 1 + (idx + 1) % len(ring)], axis=1)
    return TriMesh(np.vstack([centre, ring]), (f[:, [0, 2, 1]] if flip else f).astype(np.intp))


def _quads(
    rows: int, cols: int, closed: bool, order: tuple[int, ...] = (0, 1, 2, 0, 2, 3)
) -> NDArray[np.intp]:
    """Two triangles per cell of a ``rows x cols`` vertex grid stored row by row, its columns
    closed (and its rows too if ``closed``): the cell's corners (i, j), (i+1, j), (i+1, j+1),
    (i, j+1) taken in ``order``."""
    i = np.arange(rows if closed else rows - 1)[:, None]
    j, i2 = np.arange(cols), (i + 1) % rows
    corners = [i * cols + j, i2 * cols + j, i2 * cols + (j + 1) % cols, i * cols + (j + 1) % cols]
    return np.stack([corners[k] for k in order], axis=-1).reshape(-1, 3).astype(np.intp)


def torus(
    major: float,
    minor: float,
    *,
    arc: float = 2 * np.pi,
    segments: int = 48,
    tube_segments: int = 12,
) -> TriMesh:
    """A torus (or an arc of one) around +Z, centred at the origin.

    Args:
        major: Radius of the centre circle [m].
        minor: Radius of the tube [m].
        arc: Angle swept from +X towards +Y [rad]; ``2 pi`` closes the ring.
    """
    closed = arc >= 2 * np.pi - 1e-9
    n_u = segments if closed else max(2, int(np.ceil(segments * arc / (2 * np.pi)))) + 1
    u = np.linspace(0.0, arc, n_u, endpoint=not closed)
    w = np.linspace(0.0, 2 * np.pi, tube_segments, endpoint=False)
    U, W = np.meshgrid(u, w, indexing="ij")
    r = major + minor * np.cos(W)
    verts = np.stack([r * np.cos(U), r * np.sin(U), minor * np.sin(W)], axis=-1).reshape(-1, 3)
    mesh = TriMesh(verts, _quads(n_u, tube_segments, closed))
    if closed:
        return mesh
    # cap both ends of the tube with a fan so the arc looks solid
    caps = [
        _fan(
            [[major * np.cos(u[i]), major * np.sin(u[i]), 0.0]],
            verts[i * tube_segments : (i + 1) * tube_segments],
            flip=i == 0,
        )
        for i in (0, n_u - 1)
    ]
    return merge(mesh, *caps)


def cylinder(radius: float, length: float, *, segments: int = 32, centred: bool = True) -> TriMesh:
    """A closed cylinder along +Z (centred on the origin, or from z = 0 to ``length``)."""
    z0 = -length / 2 if centred else 0.0
    z1 = z0 + length
    bottom, top = _circle(radius, z0, segments), _circle(radius, z1, segments)
    side = _quads(2, segments, False, (0, 3, 2, 0, 2, 1))
    return merge(
        TriMesh(np.vstack([bottom, top]), np.vstack([side[0::2], side[1::2]])),
        _fan([0.0, 0.0, z0], bottom, flip=True),
        _fan([0.0, 0.0, z1], top),
    )


def cone(radius: float, height: float, *, segments: int = 32) -> TriMesh:
    """A solid cone along +Z: base disc at z = 0, apex at z = ``height``."""
    ring = _circle(radius, 0.0, segments)
    return merge(_fan([0.0, 0.0, height], ring), _fan([0.0, 0.0, 0.0], ring, flip=True))


def box(lengths: ArrayLike) -> TriMesh:
    """An axis-aligned box centred on the origin with edge lengths ``(lx, ly, lz)``."""
    h = np.asarray(lengths, dtype=float) / 2
    corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * h
    faces = np.array(
        [
            [0, 1, 3],
            [0, 3, 2],
            [4, 6, 7],
            [4, 7, 5],
            [0, 4, 5],
            [0, 5, 1],
            [2, 3, 7],
            [2, 7, 6],
            [0, 2, 6],
            [0, 6, 4],
            [1, 5, 7],
            [1, 7, 3],
        ]
    )
    return TriMesh(corners, faces.astype(np.intp))


def box_corners(lo: ArrayLike, hi: ArrayLike) -> FloatArray:
    """The 8 corners ``(8, 3)`` of the axis-aligned box from ``lo`` to ``hi`` [m], corner k
    taking axis i from ``hi`` when bit i of k is set."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    return np.array([[(lo, hi)[(k >> i) & 1][i] for i in range(3)] for k in range(8)])


def capsule(radius: float, length: float, *, segments: int = 24, rings: int = 8) -> TriMesh:
    """A capsule along +Z: a cylinder of ``length`` capped by hemispheres of ``radius``."""
    parts = [cylinder(radius, length, segments=segments)]
    phi = np.linspace(0.0, np.pi / 2, rings)
    for sign, order in ((-1.0, (0, 2, 3, 0, 1, 2)), (1.0, (0, 3, 2, 0, 2, 1))):
        ring = np.vstack([_circle(radius * np.cos(p), 0.0, segments) for p in phi])
        ring[:, 2] = np.repeat(sign * (length / 2 + radius * np.sin(phi)), segments)
        parts.append(TriMesh(ring, _quads(rings, segments, False, order)))
    return merge(*parts)


def arrow(length: float, radius: float) -> TriMesh:
    """An arrow along +Z from the origin: a shaft and a cone head, total ``length``."""
    head = min(0.35 * length, 4.0 * radius)
    shaft = cylinder(radius, length - head, centred=False)
    tip = cone(2.2 * radius, head)
    return merge(shaft, transform(tip, trans_z(length - head)))


def swing_arrow(radius: float, tube: float) -> TriMesh:
    """A three-quarter ring around +Z with a cone head: rotation about the axis."""
    arc = 1.5 * np.pi
    ring = torus(radius, tube, arc=arc)
    head_len = 5.0 * tube
    T = frame_from_z(
        [-np.sin(arc), np.cos(arc), 0.0], [radius * np.cos(arc), radius * np.sin(arc), 0.0]
    )
    return merge(ring, transform(cone(2.4 * tube, head_len), T))


def padlock(size: float) -> TriMesh:
    """A padlock of overall height about ``size``: a body box and a half-ring shackle (in XZ)."""
    body = box([0.8 * size, 0.35 * size, 0.55 * size])
    shackle = torus(0.25 * size, 0.06 * size, arc=np.pi)
    # the arc lies in the XY plane from +X to -X; turn it into the XZ plane above the body
    Rx = np.eye(4)
    Rx[:3, :3] = [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
    Rx[2, 3] = 0.27 * size
    legs = [
        transform(
            cylinder(0.06 * size, 0.12 * size, centred=False),
            trans_x(sx * 0.25 * size) @ trans_z(0.15 * size),
        )
        for sx in (-1, 1)
    ]
    return merge(body, transform(shackle, Rx), *legs)


def ellipsoid_axes(M: ArrayLike, *, floor: float = 0.0) -> tuple[FloatArray, FloatArray]:
    """Semi-axes and orientation of the ellipsoid {M x : |x| <= 1} for a 3 x k matrix M.

    With the SVD M = U S V^T, the semi-axes are the singular values s_i along the columns of
    U (docs/theory.md §2; for M = J_v the translational manipulability ellipsoid, for
    M = J_v H^-1 the acceleration ellipsoid). Missing directions (k < 3 or rank loss) get
    length 0, raised to ``floor`` so that a flat ellipsoid still renders as a disc.

    Returns:
        ``(radii, R)``: radii ``(3,)`` in the units of M, R a rotation matrix (det +1) whose
        columns are the axis directions.

    Raises:
        FtpinError: M is not 3 x k or not finite.
    """
    A = np.asarray(M, dtype=float)
    if A.ndim != 2 or A.shape[0] != 3:
        raise FtpinError(f"ellipsoid matrix must be 3 x k; got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise FtpinError("ellipsoid matrix contains NaN or infinite entries")
    if A.shape[1] == 0:
        return np.full(3, floor), np.eye(3)
    U, s, _ = np.linalg.svd(A, full_matrices=True)
    radii = np.zeros(3)
    radii[: len(s)] = s
    if np.linalg.det(U) < 0:
        U[:, 2] = -U[:, 2]
    return np.maximum(radii, floor), U
