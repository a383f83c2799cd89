"""Safe XML reading shared by the URDF and SRDF readers.

Documents are parsed with lxml with entity resolution, DTD loading and network access
disabled, and any document carrying a DOCTYPE or an entity declaration (the only way to
declare entities) is refused before libxml2 sees it, so entity bombs ("billion laughs") and
external entities (XXE) are rejected up front. Every error is a :class:`ftpin.errors.UrdfError`
naming the source, the element and the line, on one line.

Element names are read the way urdfdom (TinyXML) sees them (:func:`tag_name`), and numbers
are strict decimals (:func:`parse_number`): no ``nan``/``inf``, no xacro expressions, no
surrounding spaces, at most :data:`ftpin.limits.MAX_NUMBER_CHARS` characters.
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from typing import Any

import ftpin.limits as limits
from ftpin.errors import UrdfError
from ftpin.io.files import one_line, read_bytes, shown_path
from ftpin.limits import limit_error

__all__ = [
    "NAME_ATTRIBUTES",
    "Element",
    "XmlContext",
    "check_no_dtd",
    "decode_utf8",
    "document_text",
    "first_child",
    "looks_like_xml",
    "parse_number",
    "parse_xml_safely",
    "read_document",
    "tag_name",
    "xml_children",
]

Element = Any
"""An ``lxml.etree._Element`` (lxml ships no type stubs here); it has ``sourceline``."""

#: Attributes that hold names (of the robot, links, joints, materials, groups), bounded by
#: :data:`ftpin.limits.MAX_NAME_CHARS` in every document :func:`parse_xml_safely` reads.
NAME_ATTRIBUTES: tuple[str, ...] = ("name", "link", "joint", "parent_link", "group", "parent_group")

# linear time: a digit run has one way to match (no \d+\.?\d* split to backtrack over)
_DECIMAL = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_DTD_DECLARATION = re.compile(r"<!(?:DOCTYPE|ENTITY)", re.IGNORECASE)
_NON_FINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.IGNORECASE)
_DOCUMENTS = {"URDF": ("a URDF", "MAX_URDF_BYTES"), "SRDF": ("an SRDF", "MAX_SRDF_BYTES")}


@dataclass
class XmlContext:
    """Error and warning helper bound to one source document.

    Attributes:
        source: The file path, or ``"<string>"``.
        warnings: Warnings collected so far, each ``"<element> (line N): <message>"``.
    """

    source: str
    warnings: list[str] = field(default_factory=list)

    def warn(self, message: str, element: str, line: int | None) -> None:
        """Record a warning about ``element`` (at ``line``, when known)."""
        where = f" (line {line})" if line is not None else ""
        self.warnings.append(f"{element}{where}: {message}")

    def fail(self, reason: str, element: str = "", line: int | None = None) -> UrdfError:
        """The :class:`UrdfError` for ``reason`` at ``element``/``line`` (to be raised)."""
        return UrdfError(reason, source=self.source, element=element, line=line)


def looks_like_xml(text: str) -> bool:
    """True when ``text`` is XML rather than a path: starts with ``<`` or contains ``<robot``."""
    return text.lstrip().startswith("<") or "<robot" in text


def decode_utf8(data: bytes, source: str) -> str:
    """Decode a document's bytes (UTF-8, optional BOM).

    Raises:
        UrdfError: The bytes are not UTF-8 (names the offset and line of the first bad byte).
    """
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise UrdfError(
            f"not UTF-8 text (invalid byte 0x{data[exc.start]:02x} at offset {exc.start}); "
            "save the file as UTF-8",
            source=source,
            line=line,
        ) from exc


def document_text(doc: str | bytes, source: str, what: str) -> str:
    """A URDF or SRDF (``what``) given as text or UTF-8 bytes, as text within its size limit.

    Raises:
        UrdfError: Neither ``str`` nor ``bytes``, or bytes that are not UTF-8.
        LimitError: More characters than ``ftpin.limits.MAX_URDF_BYTES`` / ``MAX_SRDF_BYTES``.
    """
    if isinstance(doc, bytes):
        doc = decode_utf8(doc, source)
    if not isinstance(doc, str):
        raise UrdfError(
            f"expected {what} text (str or bytes), got {type(doc).__name__}", source=source
        )
    limit = _DOCUMENTS[what][1]
    if len(doc) > getattr(limits, limit):
        raise limit_error(
            f"{what} {source}",
            len(doc),
            limit,
            unit="characters",
            hint=f"raise ftpin.limits.{limit} to read larger {what}s",
        )
    return doc


def read_document(doc: object, what: str) -> tuple[str, str]:
    """``(text, source)`` of a URDF or SRDF (``what``) given as a path, XML text or bytes.

    A ``str`` is XML when :func:`looks_like_xml`, else a path, like any ``os.PathLike``; a
    file is read only if it is a regular file within its size limit
    (:func:`ftpin.io.files.read_bytes`).

    Raises:
        UrdfError: Not a path, text or bytes; a missing, non-regular or unreadable file; not
            UTF-8.
        LimitError: Over ``ftpin.limits.MAX_URDF_BYTES`` / ``MAX_SRDF_BYTES``.
    """
    if isinstance(doc, bytes) or (isinstance(doc, str) and looks_like_xml(doc)):
        source = "<bytes>" if isinstance(doc, bytes) else "<string>"
        return document_text(doc, source, what), source
    if not isinstance(doc, (str, os.PathLike)):
        raise UrdfError(
            f"expected {_DOCUMENTS[what][0]} path or XML string, got {type(doc).__name__}",
            source=repr(doc)[:80],
        )
    source = shown_path(doc)
    data = read_bytes(doc, what, _DOCUMENTS[what][1], error=lambda m: UrdfError(m, source=source))
    return decode_utf8(data, source), source


def parse_xml_safely(text: str, source: str = "<string>", what: str = "URDF") -> Element:
    """Parse XML text with no entity expansion, no DTD, no network; return the root element.

    Args:
        text: The document.
        source: Name used in error messages.
        what: Kind of document in error messages (``"URDF"``, ``"SRDF"``).

    Returns:
        The root ``lxml.etree._Element`` (with ``sourceline``).

    Raises:
        UrdfError: The text is not well-formed XML (libxml2's message, on one line and
            shortened), declares a DOCTYPE/entities, or holds a name (:data:`NAME_ATTRIBUTES`)
            longer than :data:`ftpin.limits.MAX_NAME_CHARS`.
    """
    from lxml import etree  # lxml is imported on first use: it is slow to import

    parser = etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
        recover=False,
        encoding="utf-8",  # the text is decoded already: ignore a declared encoding
    )
    if not isinstance(text, str):
        raise UrdfError(f"expected {what} text (str), got {type(text).__name__}", source=source)
    try:
        data = text.encode("utf-8")
    except UnicodeEncodeError as exc:
        raise UrdfError(
            f"the text holds a character that is not valid Unicode at offset {exc.start}",
            source=source,
            line=text.count("\n", 0, exc.start) + 1,
        ) from exc
    if not data.strip():
        raise UrdfError(f"empty document; a {what} is an XML document", source=source)
    check_no_dtd(text, source, what)  # before libxml2 sees it: no entity is ever expanded
    try:
        root = etree.fromstring(data, parser=parser)  # no DOCTYPE: check_no_dtd ran
    except etree.XMLSyntaxError as exc:
        line = exc.lineno if isinstance(exc.lineno, int) and exc.lineno > 0 else None
        msg = one_line(exc.msg or str(exc))
        raise UrdfError(f"not well-formed XML: {msg}", source=source, line=line) from None
    max_name = limits.MAX_NAME_CHARS
    for el in root.iter():
        if not isinstance(el.tag, str):  # an entity reference left unexpanded
            raise UrdfError(
                f"entity reference {one_line(str(el))} is not allowed in a {what}",
                source=source,
                line=el.sourceline,
            )
        for attr in NAME_ATTRIBUTES:
            value = el.get(attr)
            if value is not None and len(value) > max_name:
                raise UrdfError(
                    f"<{tag_name(el)}> {attr}={one_line(value, 40)!r} is {len(value)} characters "
                    f"long, over the limit of {max_name} (ftpin.limits.MAX_NAME_CHARS)",
                    source=source,
                    line=el.sourceline,
                )
    return root


def check_no_dtd(text: str, source: str, what: str) -> None:
    """Refuse a document that declares a DOCTYPE or an entity (the only way to declare one).

    Raises:
        UrdfError: Names the declaration's line.
    """
    declaration = _DTD_DECLARATION.search(text)
    if declaration is not None:
        raise UrdfError(
            f"{declaration.group(0)} declaration found; DTDs and entity declarations are not "
            f"allowed in a {what} (remove the <!DOCTYPE ...> block)",
            source=source,
            line=text.count("\n", 0, declaration.start()) + 1,
        )


def tag_name(el: Element) -> str:
    """Element name as urdfdom (TinyXML) sees it: ``prefix:local`` or ``local``."""
    tag = el.tag
    if not tag.startswith("{"):
        return str(tag)
    local = tag.rsplit("}", 1)[1]
    return f"{el.prefix}:{local}" if el.prefix else local


def xml_children(el: Element, tag: str) -> list[Element]:
    """The child elements of ``el`` named ``tag`` (see :func:`tag_name`), in document order."""
    return [c for c in el if isinstance(c.tag, str) and tag_name(c) == tag]


def first_child(el: Element, tag: str) -> Element | None:
    """The first child element of ``el`` named ``tag``, or ``None``."""
    return next(iter(xml_children(el, tag)), None)


def parse_number(
    ctx: XmlContext, text: str, element: str, attr: str, line: int | None, what: str = "a number"
) -> float:
    """A finite decimal number from attribute text.

    Args:
        ctx: The document's error context.
        text: The attribute's text (one number).
        element: The element at fault in messages, e.g. ``"joint 'j1'"``.
        attr: The attribute in messages, e.g. ``"<origin> xyz"``.
        line: The element's line, when known.
        what: What would be valid, e.g. ``"a finite number"``.

    Raises:
        UrdfError: Not a decimal number (names xacro leftovers and surrounding spaces), not
            finite, or longer than :data:`ftpin.limits.MAX_NUMBER_CHARS` characters.
    """

    def fail(why: str) -> UrdfError:
        return ctx.fail(why, element, line)

    if len(text) > limits.MAX_NUMBER_CHARS:
        raise fail(
            f"{attr}={one_line(text, 40)!r} is not a number of at most "
            f"{limits.MAX_NUMBER_CHARS} characters (ftpin.limits.MAX_NUMBER_CHARS): it has "
            f"{len(text)}; {attr} must be {what}"
        )
    if _DECIMAL.fullmatch(text):
        value = float(text)
        if math.isfinite(value):
            return value
    if _NON_FINITE.fullmatch(text.strip()) or _DECIMAL.fullmatch(text):
        raise fail(f"{attr}={text!r} is not finite; {attr} must be {what}")
    if "${" in text or "$(" in text:
        raise fail(
            f"{attr}={text!r} is an unexpanded xacro expression; give ftpin the .xacro file "
            f"itself, or run xacro to produce a URDF ({attr} must be {what})"
        )
    if _DECIMAL.fullmatch(text.strip()):
        raise fail(
            f"{attr}={text!r} has spaces around the number; write it without them "
            f"({attr} must be {what})"
        )
    raise fail(
        f"{attr}={one_line(text, 60)!r} is not a number; {attr} must be {what} "
        "(decimal, e.g. 0.5 or 1e-3)"
    )
