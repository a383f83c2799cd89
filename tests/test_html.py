"""ftpin.viz.html: the packed commands decode to what went in; the page fetches nothing."""

from __future__ import annotations

import base64
import gzip
import struct

import umsgpack

from ftpin.viz.html import CONTENT_SECURITY_POLICY, pack_commands, static_html


def _unpack(s: str) -> list[dict]:
    """The inverse of the page's JavaScript: base64 -> gunzip -> length-prefixed msgpack."""
    buf = gzip.decompress(base64.b64decode(s))
    out, k = [], 0
    while k + 4 <= len(buf):
        (n,) = struct.unpack(">I", buf[k : k + 4])
        out.append(umsgpack.unpackb(buf[k + 4 : k + 4 + n]))
        k += 4 + n
    assert k == len(buf)
    return out


def test_pack_commands_round_trip_and_compresses_repetitive_meshes():
    mesh = "<COLLADA>" + "<p>0 1 2 3</p>" * 20_000 + "</COLLADA>"
    commands = [
        {"type": "set_object", "path": "/meshcat/a", "object": {"data": mesh}},
        {"type": "set_transform", "path": "/meshcat/a", "matrix": [1.0, 0.0, 2.5] * 5 + [1.0]},
        {"type": "delete", "path": "/meshcat/b"},
    ]
    packed = pack_commands(commands)
    assert _unpack(packed) == commands
    assert len(packed) < len(mesh) / 5  # gzip on the verbose XML


def test_static_page_has_the_policy_escapes_the_title_and_frames_the_box():
    page = static_html(
        [{"type": "delete", "path": "/x"}],
        title="<arm & co>",
        frame_box=([[0, 0, 0], [1, 1, 1]], [1.0, 0.0, 0.0]),
    )
    assert f'content="{CONTENT_SECURITY_POLICY}"' in page
    assert "default-src 'none'" in CONTENT_SECURITY_POLICY  # nothing is fetched
    assert "<title>&lt;arm &amp; co&gt;</title>" in page
    assert "ftpinBox = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]" in page
    assert (
        "http://" not in page.split("<script>")[0] and "https://" not in page.split("<script>")[0]
    )
