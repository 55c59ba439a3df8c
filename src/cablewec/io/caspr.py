"""CASPR model files in and out: ``*_bodies.xml`` and ``*_cables.xml`` of CASPR (the MATLAB
Cable-robot Analysis and Simulation Platform for Research, github.com/darwinlau/CASPR,
``data/model_config/models/``) as a :class:`~cablewec.model.robot.Robot`, and back.

The schema, as CASPR's model files and its loaders use it:

* bodies file: ``<bodies_system><links>`` (older files: ``<links>`` as the root) holding one
  ``<link_rigid num="1" name=...>`` per body, each with ``<joint type=... q_initial=...>``,
  ``<physical>`` (``<mass>``, ``<com_location>``, ``<end_location>``, ``<inertia>``) and
  ``<parent>`` (``<num>`` 0 = the frame, ``<location>`` of the joint in the parent's frame);
* cables file: ``<cables default_cable_set=ID>`` holding ``<cable_set id=ID>`` elements, each
  holding one ``<cable_ideal name=... attachment_reference="com"|"joint">`` per cable with
  ``<properties>`` (``<force_min>``, ``<force_max>``, N) and ``<attachments>``: two
  ``<attachment>`` elements, ``<link>`` (0 = the frame, 1 = the platform) and ``<location>``.

What a point-cable robot of one platform is, CASPR's files say as follows, and this module reads:

* the platform is the one rigid link; its frame (the joint frame) is the platform frame of
  cablewec, whose origin a pose places. ``com_location`` is the centre of mass in it
  (:attr:`Robot.com`); ``mass`` is the platform mass (gravity 9.81 m/s^2 along -z, as in CASPR).
* a platform attachment with ``attachment_reference="joint"`` is given in the platform frame, one
  with ``"com"`` relative to the centre of mass (in the platform's axes): the platform-frame
  point is then ``com_location + location``. Frame anchors (link 0) are world coordinates.
* joints: ``SPATIAL_EULER_XYZ`` (``q = x, y, z, a, b, c``, the rotation ``Rx(a) Ry(b) Rz(c)``,
  angles in radians) is a spatial robot; ``PLANAR_XY`` / ``PLANAR_XZ`` / ``PLANAR_YZ``
  (``q = p, q, theta``, the rotation about +z / +y / +x) are planar robots in plane ``xy`` /
  ``xz`` / ``yz`` (the same axes and sense as cablewec's planes). ``q_initial`` becomes the
  named pose ``home``, its angles in cablewec's convention (``Rz(rz) Ry(ry) Rx(rx)``), its
  position moved by the parent ``location`` (a pose places the platform frame's origin in world
  coordinates; CASPR's ``q`` is relative to the joint's location).

Refused, with one line naming the file and the element: more than one link (multi-link bodies),
joints other than the four above (spherical, translational, revolute ... ), cables other than
``cable_ideal`` (springs, variable stiffness ...), attachments other than points (pulleys),
cables not running from the frame to the platform, planar robots with points off their plane,
and malformed XML, missing elements, non-numbers, NaN and infinities, as everywhere in cablewec.
XML is parsed by ``defusedxml``: documents that declare entities are refused (they can expand
without bound), as are external references; a ``<!DOCTYPE>`` naming CASPR's DTD is read without
opening it; files are read with the input size cap of :mod:`cablewec._base.reading`.

:func:`caspr_documents` / :func:`write_caspr` write a robot in the same schema: the bodies and
cables files, and the (empty) trajectories file CASPR's model loader requires; CASPR finds a model
through a line of its ``data/model_config/models/models_list.csv``
(:attr:`CasprExport.models_list_entry`).
"""

from __future__ import annotations

import contextlib
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

import numpy as np

from cablewec._base import arguments
from cablewec._base.atomic import atomic_write_bytes, output_transaction, write_failed
from cablewec._base.errors import CablewecError
from cablewec._base.numbers import read_float, read_int
from cablewec.io.robot_file import _finite, _short, read_text
from cablewec.model.features import ALL, require_features
from cablewec.model.orientations import default_angles, euler_matrix
from cablewec.model.pose import embed, orientation
from cablewec.model.robot import PLANE_AXES, Robot

__all__ = ["CasprModel", "CasprExport", "read_caspr", "caspr_documents", "write_caspr",
           "JOINT_TYPES"]

#: CASPR joint type -> (cablewec model, plane).
JOINT_TYPES = {
    "SPATIAL_EULER_XYZ": ("spatial", None),
    "PLANAR_XY": ("planar", "xy"),
    "PLANAR_XZ": ("planar", "xz"),
    "PLANAR_YZ": ("planar", "yz"),
}
#: Why other joint types cannot be imported (matched by prefix).
_REFUSED_JOINTS = (
    ("SPATIAL_QUATERNION", "a quaternion joint: give the platform as SPATIAL_EULER_XYZ"),
    ("SPHERICAL", "a spherical joint (rotation about a fixed point): cablewec's platforms "
                  "translate and rotate"),
    ("S_", "a spherical joint (rotation about a fixed point): cablewec's platforms translate "
           "and rotate"),
    ("T_", "a translational joint (no rotation): cablewec's platforms translate and rotate"),
    ("R_", "a revolute joint (one rotation): not a cable-driven platform"),
    ("P_", "a prismatic joint: not a cable-driven platform with 3 or 6 dofs"),
    ("U_", "a universal joint (two rotations): not a cable-driven platform"),
)
#: Gravity CASPR's models assume (m/s^2, along world -z).
CASPR_GRAVITY = 9.81
_POINT_CABLE = "cable_ideal"


# -- reading XML -------------------------------------------------------------------------------
def _parse_xml(path, what: str) -> ET.Element:
    """The root element of the XML file ``path`` (read with the input size cap,
    :func:`~cablewec.io.robot_file.read_text`), parsed by ``defusedxml``: entity declarations
    (which can expand without bound) and external references are refused; a ``<!DOCTYPE>``
    (CASPR's DTD, an inline ``<!ATTLIST>``) is read, never opened. Any failure is a one-line
    :class:`CablewecError`."""
    import defusedxml
    from defusedxml.ElementTree import fromstring

    src = str(path)
    text = read_text(path, what)
    try:
        return fromstring(text)
    except defusedxml.EntitiesForbidden:
        raise CablewecError("declares XML entities (<!ENTITY ...>), which CASPR's model files "
                            "do not use; refused: they can expand without bound",
                            source=src) from None
    except defusedxml.DefusedXmlException as e:  # an external reference
        raise CablewecError(f"refers to an external resource ({e}), which CASPR's model files "
                            f"do not; refused", source=src) from None
    except ET.ParseError as e:
        line, column = e.position
        raise CablewecError(f"not well-formed XML: {expat.ErrorString(e.code)} (line "
                            f"{line}, column {column + 1})", source=src) from None


class _Reader:
    """Field access on one parsed file, every error naming the file and the element."""

    def __init__(self, path, what: str):
        self.src = str(path)
        self.root = _parse_xml(path, what)

    def error(self, where: str, message: str) -> CablewecError:
        return CablewecError(message, source=self.src, field=where)

    def child(self, el: ET.Element, tag: str, where: str, *, required: bool = True):
        found = el.findall(tag)
        if not found:
            if required:
                raise self.error(where, f"missing element <{tag}>")
            return None
        if len(found) > 1:
            raise self.error(f"{where}/{tag}", f"<{tag}> is given {len(found)} times; give it "
                                               f"once")
        return found[0]

    def text(self, el: ET.Element, tag: str, where: str, *, required: bool = True):
        c = self.child(el, tag, where, required=required)
        if c is None:
            return None
        return c.text or ""

    def numbers(self, text: str | None, where: str, count: int | None) -> list[float]:
        # ASCII blanks only: str.split() would also split on Unicode spaces (U+2003 ...)
        parts = re.split(r"[ \t\r\n\f\v,]+", (text or "").strip(" \t\r\n\f\v,"))
        parts = [p for p in parts if p]
        try:
            vals = [read_float(p) for p in parts]
        except ValueError:
            raise self.error(where, f"expected numbers separated by spaces, got "
                                    f"{_short(text)}") from None
        if count is not None and len(vals) != count:
            raise self.error(where, f"expected {count} numbers, got {len(vals)}")
        for v in vals:
            _finite(v, self.src, where)
        return vals

    def number(self, el: ET.Element, tag: str, where: str) -> float:
        return self.numbers(self.text(el, tag, where), f"{where}/{tag}", 1)[0]

    def vector(self, el: ET.Element, tag: str, where: str) -> list[float]:
        return self.numbers(self.text(el, tag, where), f"{where}/{tag}", 3)

    def integer(self, el: ET.Element, tags: tuple[str, ...], where: str) -> int:
        for tag in tags:
            c = self.child(el, tag, where, required=False)
            if c is not None:
                try:
                    return read_int(c.text or "")
                except ValueError:
                    raise self.error(f"{where}/{tag}", f"expected a link number, got "
                                                       f"{_short(c.text)}") from None
        raise self.error(where, f"missing element <{tags[0]}>")


def _label(el: ET.Element, attr: str) -> str:
    """An element in a message: its tag and (cut to 40 characters) its name."""
    val = el.get(attr)
    if not val:
        return el.tag
    return f'{el.tag} "{val if len(val) <= 40 else val[:37] + "..."}"'


# -- the model read ----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class CasprModel:
    """A robot read from CASPR's model files (:func:`read_caspr`).

    Attributes
    ----------
    robot : Robot
        The robot; its named pose ``home`` is CASPR's ``q_initial``.
    home : numpy.ndarray, shape (pose_dim,)
        The home pose, radians, cablewec's convention (the same as ``robot.named_poses["home"]``).
    joint_type : str
        CASPR's joint type, e.g. ``"SPATIAL_EULER_XYZ"``.
    cable_set : str
        The cable set read.
    cable_sets : tuple of str
        Every cable set of the cables file.
    references : tuple of str
        Each cable's ``attachment_reference`` (``"com"`` or ``"joint"``).
    sources : tuple of str
        The bodies and cables files.
    notes : tuple of str
        What the conversion did beyond copying numbers (centre-of-mass references, a parent
        location, a missing ``q_initial``), for the robot file's header.
    """

    robot: Robot
    home: np.ndarray
    joint_type: str
    cable_set: str
    cable_sets: tuple[str, ...]
    references: tuple[str, ...]
    sources: tuple[str, str]
    notes: tuple[str, ...] = ()

    def header(self) -> list[str]:
        """Comment lines saying where the robot came from, for the robot file written."""
        refs = ", ".join(f"{r} ({self.references.count(r)} cables)"
                         for r in sorted(set(self.references)))
        others = [s for s in self.cable_sets if s != self.cable_set]
        lines = [
            "Imported from CASPR model files by `cablewec import caspr`:",
            f"  bodies: {self.sources[0]}",
            f"  cables: {self.sources[1]}, cable set {self.cable_set!r}"
            + (f" (others in the file: {', '.join(repr(s) for s in others)})" if others else ""),
            f"  joint {self.joint_type}; attachment_reference {refs}.",
            "Points on the platform are in its joint frame, the frame a pose places; home is "
            "CASPR's q_initial"
            + (" (angles from CASPR's Rx Ry Rz to cablewec's Rz Ry Rx)." if not self.robot.planar
               else "."),
            *self.notes,
            "Not read: inertia, end_location, q_min / q_max, display settings.",
        ]
        return lines


def _joint(rd: _Reader, link: ET.Element, where: str) -> tuple[str, str, str | None, ET.Element]:
    joint = rd.child(link, "joint", where)
    jwhere = f"{where}/joint"
    jtype = joint.get("type")
    if jtype is None:
        raise rd.error(jwhere, "missing attribute type (the joint type, e.g. "
                               "SPATIAL_EULER_XYZ or PLANAR_XY)")
    jtype = jtype.strip()
    if jtype in JOINT_TYPES:
        model, plane = JOINT_TYPES[jtype]
        return jtype, model, plane, joint
    supported = ", ".join(JOINT_TYPES)
    for prefix, why in _REFUSED_JOINTS:
        if jtype.startswith(prefix):
            raise rd.error(f"{jwhere}@type", f"joint type {jtype} is {why}; supported: "
                                             f"{supported}")
    raise rd.error(f"{jwhere}@type", f"unknown joint type {_short(jtype)}; supported: "
                                     f"{supported}")


def _links(rd: _Reader) -> ET.Element:
    root = rd.root
    if root.tag == "links":
        return root
    if root.tag != "bodies_system":
        raise rd.error(root.tag, f"the root element is <{root.tag}>, not <bodies_system> or "
                                 f"<links>: not a CASPR bodies file")
    return rd.child(root, "links", "bodies_system")


def _read_bodies(rd: _Reader) -> dict:
    links = _links(rd)
    lwhere = "links" if links is rd.root else "bodies_system/links"
    others = [c for c in links if c.tag != "link_rigid"]
    if others:
        c = others[0]
        raise rd.error(f"{lwhere}/{_label(c, 'name')}", f"a <{c.tag}> is not supported: "
                                                       f"cablewec reads one <link_rigid>")
    rigid = links.findall("link_rigid")
    if not rigid:
        raise rd.error(lwhere, "missing element <link_rigid> (the platform)")
    if len(rigid) > 1:
        raise rd.error(lwhere, f"{len(rigid)} rigid links (a multi-link body): cablewec models "
                               f"one platform moved by point cables, a CASPR model with one "
                               f"<link_rigid>")
    link = rigid[0]
    where = f"{lwhere}/{_label(link, 'name')}"
    num = link.get("num", "1").strip()
    if num != "1":
        raise rd.error(f"{where}@num", f"the platform is link 1, got num={_short(num)}")
    jtype, model, plane, joint = _joint(rd, link, where)
    dof = 6 if model == "spatial" else 3
    q_text = joint.get("q_initial")
    q = ([0.0] * dof if q_text is None
         else rd.numbers(q_text, f"{where}/joint@q_initial", dof))
    phys = rd.child(link, "physical", where)
    pwhere = f"{where}/physical"
    mass = rd.number(phys, "mass", pwhere)
    if mass < 0:
        raise rd.error(f"{pwhere}/mass", f"mass must be >= 0, got {mass}")
    com = rd.vector(phys, "com_location", pwhere)
    parent = rd.child(link, "parent", where, required=False)
    offset = [0.0, 0.0, 0.0]
    if parent is not None:
        awhere = f"{where}/parent"
        pnum = rd.integer(parent, ("num",), awhere)
        if pnum != 0:
            raise rd.error(f"{awhere}/num", f"the platform's parent must be the frame (0), got "
                                            f"{pnum}")
        if rd.child(parent, "location", awhere, required=False) is not None:
            offset = rd.vector(parent, "location", awhere)
    return dict(name=link.get("name"), joint=jtype, model=model, plane=plane, q=q, mass=mass,
                com=com, offset=offset, where=where, q_given=q_text is not None)


def _cable_set(rd: _Reader, cable_set: str | None) -> tuple[ET.Element, str, tuple[str, ...]]:
    root = rd.root
    if root.tag != "cables":
        raise rd.error(root.tag, f"the root element is <{root.tag}>, not <cables>: not a CASPR "
                                 f"cables file")
    sets = root.findall("cable_set")
    ids = tuple(s.get("id", "") for s in sets)
    if not sets:
        raise rd.error("cables", "missing element <cable_set>")
    want = cable_set if cable_set is not None else root.get("default_cable_set")
    if want is None:
        raise rd.error("cables@default_cable_set", f"missing attribute default_cable_set: "
                                                   f"choose a set (--cable-set) among "
                                                   f"{', '.join(map(repr, ids))}")
    chosen = [s for s in sets if s.get("id") == want]
    if not chosen:
        known = ", ".join(map(repr, ids))
        if cable_set is not None:  # the caller's value (--cable-set), looked up in the file
            raise CablewecError(f"no cable set {want!r} in {rd.src}; its sets: {known}",
                                field="cable_set")
        raise CablewecError(f"no cable set {want!r} in the file; its sets: {known}",
                            source=rd.src, field="cables@default_cable_set")
    if len(chosen) > 1:
        raise rd.error(f'cable_set "{want}"', "the id is given to more than one <cable_set>")
    return chosen[0], want, ids


def _read_cables(rd: _Reader, cable_set: str | None) -> dict:
    el, set_id, ids = _cable_set(rd, cable_set)
    swhere = f'cable_set "{set_id}"'
    cables = []
    for i, c in enumerate(el):
        where = f"{swhere}/{_label(c, 'name')}" if c.get("name") else f"{swhere}/{c.tag}[{i + 1}]"
        if c.tag != _POINT_CABLE:
            raise rd.error(where, f"a <{c.tag}> is not an ideal (rigid, massless) cable: "
                                  f"cablewec models <{_POINT_CABLE}> cables only")
        ref = c.get("attachment_reference")
        if ref is None:
            raise rd.error(f"{where}@attachment_reference", "missing attribute "
                                                             "attachment_reference (com or joint)")
        if ref.strip() not in ("com", "joint"):  # as CASPR compares them: lower case
            raise rd.error(f"{where}@attachment_reference",
                           f"expected com or joint, got {_short(ref)}")
        ref = ref.strip()
        props = rd.child(c, "properties", where)
        lo = rd.number(props, "force_min", f"{where}/properties")
        hi = rd.number(props, "force_max", f"{where}/properties")
        if lo < 0:
            raise rd.error(f"{where}/properties/force_min", f"must be >= 0 (cables only pull), "
                                                            f"got {lo}")
        if lo > hi:
            raise rd.error(f"{where}/properties", f"force_min {lo} > force_max {hi}")
        atts = rd.child(c, "attachments", where)
        awhere = f"{where}/attachments"
        ends = {}
        for j, a in enumerate(atts):
            at = f"{awhere}/{a.tag}[{j + 1}]"
            if a.tag != "attachment":
                raise rd.error(at, f"a <{a.tag}> is not a point attachment (pulleys are not "
                                   f"imported): choose a cable set of point attachments")
            link = rd.integer(a, ("link", "link_num"), at)
            if link not in (0, 1):
                raise rd.error(f"{at}/link", f"link {link} does not exist: 0 is the frame, 1 the "
                                             f"platform")
            if link in ends:
                raise rd.error(at, f"a second attachment on link {link}: a cable runs from the "
                                   f"frame (link 0) to the platform (link 1)")
            ends[link] = (rd.vector(a, "location", at), f"{at}/location")
        if len(ends) != 2:
            raise rd.error(awhere, f"{len(ends)} attachments: a cable runs from the frame "
                                   f"(link 0) to the platform (link 1)")
        cables.append(dict(ref=ref, t=(lo, hi), anchor=ends[0], attachment=ends[1]))
    if len(cables) < 2:
        raise rd.error(swhere, f"a robot needs at least 2 cables, got {len(cables)}")
    return dict(set=set_id, sets=ids, cables=cables)


def _in_plane(rd: _Reader, point: list[float], plane: str | None, where: str, jtype: str):
    """The point's coordinates in the robot's space: all three, or the plane's two (the third
    must be 0)."""
    if plane is None:
        return list(point)
    i, j, normal = PLANE_AXES[plane]
    if point[normal] != 0.0:
        raise rd.error(where, f"a {jtype} robot's points lie in its plane: "
                              f"{'xyz'[normal]} must be 0, got {point[normal]!r}")
    return [point[i], point[j]]


def _home(model: str, q: list[float], offset: list[float], plane: str | None) -> np.ndarray:
    if model == "planar":
        i, j, _ = PLANE_AXES[plane]
        return np.array([q[0] + offset[i], q[1] + offset[j], q[2]])
    angles = default_angles(euler_matrix("XYZ", [q[3:]]))[0]
    return np.array([q[0] + offset[0], q[1] + offset[1], q[2] + offset[2], *angles])


def read_caspr(bodies, cables, *, cable_set: str | None = None,
               name: str | None = None) -> CasprModel:
    """Read a robot from CASPR's bodies and cables files.

    Parameters
    ----------
    bodies, cables : str or path
        The ``*_bodies.xml`` and ``*_cables.xml`` files.
    cable_set : str, optional
        The ``<cable_set id=...>`` to read; default the file's ``default_cable_set``.
    name : str, optional
        The robot's name; default the link's ``name`` (the bodies file's stem if the link has
        none or a generic ``Link N``).

    Returns
    -------
    CasprModel
        The robot (with the named pose ``home``), its home pose and where it came from.

    Raises
    ------
    CablewecError
        One line naming the file, the element and the problem (see the module's docstring for
        what is refused).

    Examples
    --------
    >>> m = read_caspr("CoGiRo_bodies.xml", "CoGiRo_cables.xml")  # doctest: +SKIP
    >>> m.robot.m, m.cable_set  # doctest: +SKIP
    (8, 'original')
    """
    arguments.path(bodies, "bodies", "CASPR bodies file")
    arguments.path(cables, "cables", "CASPR cables file")
    arguments.text(cable_set, "cable_set", optional=True)
    arguments.text(name, "name", optional=True)
    brd = _Reader(bodies, "a CASPR bodies file")
    crd = _Reader(cables, "a CASPR cables file")
    body = _read_bodies(brd)
    cab = _read_cables(crd, cable_set)
    plane, jtype = body["plane"], body["joint"]
    pwhere = f"{body['where']}/physical/com_location"
    com = _in_plane(brd, body["com"], plane, pwhere, jtype)
    _in_plane(brd, body["offset"], plane, f"{body['where']}/parent/location", jtype)
    anchors, attachments = [], []
    for c in cab["cables"]:
        (a, awhere), (b, bwhere) = c["anchor"], c["attachment"]
        anchors.append(_in_plane(crd, a, plane, awhere, jtype))
        b = _in_plane(crd, b, plane, bwhere, jtype)
        if c["ref"] == "com":  # relative to the centre of mass, in the platform's axes
            b = [bi + ci for bi, ci in zip(b, com, strict=True)]
        attachments.append(b)
    home = _home(body["model"], body["q"], body["offset"], plane)
    label = body["name"]
    if name is not None and not name.isprintable():
        raise CablewecError("a name is printable text", field="name")
    if name is None:
        generic = (label is None or not label.isprintable()
                   or re.fullmatch(r"(?i)\s*link\s*\d*\s*", label))
        name = re.sub(r"_bodies$", "", Path(bodies).stem) if generic else label.strip()
    t = np.array([c["t"] for c in cab["cables"]])
    robot = Robot(model=body["model"], plane=plane, anchors=anchors, attachments=attachments,
                  t_min=t[:, 0], t_max=t[:, 1], mass=body["mass"], gravity=CASPR_GRAVITY,
                  name=name, source=str(bodies), com=com, named_poses={"home": home})
    refs = tuple(c["ref"] for c in cab["cables"])
    notes = []
    if "com" in refs:
        notes.append("Cables with attachment_reference com: attachment = com_location + "
                     "location.")
    if any(body["offset"]):
        notes.append(f"home's position includes the joint's parent location "
                     f"({' '.join(repr(v) for v in body['offset'])}).")
    if not body["q_given"]:
        notes.append("No q_initial in the bodies file: home is CASPR's default, q = 0.")
    return CasprModel(robot=robot, home=robot.named_poses["home"], joint_type=jtype,
                      cable_set=cab["set"], cable_sets=cab["sets"], references=refs,
                      sources=(str(bodies), str(cables)), notes=tuple(notes))


# -- writing -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class CasprExport:
    """What :func:`write_caspr` wrote.

    Attributes
    ----------
    paths : tuple of Path
        The bodies, cables and trajectories files.
    models_list_entry : str
        The line to add to CASPR's ``data/model_config/models/models_list.csv`` for CASPR to
        find the model (its folder assumed at ``models/SCDM/<planar|spatial>_manipulators/``).
    """

    paths: tuple[Path, ...]
    models_list_entry: str


def _stem(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9]+", "_", name).strip("_")
    return s or "robot"


def _fmt(values) -> str:
    """Numbers as CASPR's files give them, separated by spaces; each reads back to the same
    double."""
    return " ".join(repr(float(v) + 0.0) for v in np.asarray(values, float).ravel())


def _sub(parent: ET.Element, tag: str, text: str | None = None, **attrs) -> ET.Element:
    el = ET.SubElement(parent, tag, {k: v for k, v in attrs.items()})
    if text is not None:
        el.text = text
    return el


def _document(root: ET.Element, doctype: str | None = None) -> str:
    ET.indent(root, space="  ")
    head = '<?xml version="1.0" encoding="utf-8"?>\n'
    if doctype:
        head += doctype + "\n"
    return head + ET.tostring(root, encoding="unicode") + "\n"


#: The robot features (:mod:`cablewec.model.features`) CASPR's model files can hold: all but
#: swivel pulleys (``cable_ideal`` has point anchors). A constant external wrench and a wrench
#: point apart from the centre of mass have no CASPR field either; they are refused below with
#: their own messages.
EXPORT_SUPPORTED = ALL - {"pulleys"}


def _exportable(robot: Robot) -> None:
    src = robot.source
    if np.any(robot.external_wrench != 0.0):
        raise CablewecError("CASPR's model files have no constant external wrench: remove it "
                            "to export", source=src, field="platform.external_wrench")
    if np.any(robot.wrench_point != robot.com):
        raise CablewecError("CASPR's model files have no wrench point apart from the centre of "
                            "mass: remove it to export", source=src,
                            field="platform.wrench_point")
    # the robot features the export writes (cablewec.model.features): point anchors only
    require_features(robot, EXPORT_SUPPORTED, analysis="the CASPR export (point anchors, "
                     "cable_ideal)", hint="remove them to export")
    gravity_acts = robot.mass != 0.0 and not (robot.planar and robot.plane == "xy")
    if gravity_acts and robot.gravity != CASPR_GRAVITY:
        raise CablewecError(f"CASPR's models use gravity {CASPR_GRAVITY} m/s^2; this robot's "
                            f"weight acts with {robot.gravity!r}", source=src, field="gravity")


def _q(robot: Robot, pose: np.ndarray) -> list[float]:
    """CASPR's q of a cablewec pose (radians): planar as it is, spatial with the angles of
    ``Rx(a) Ry(b) Rz(c)``."""
    if robot.planar:
        return [float(v) for v in pose]
    Q = orientation(robot, pose[None, :])[0]
    # Q = Rx(a) Ry(b) Rz(c)  <=>  Q^T = Rz(-c) Ry(-b) Rx(-a): cablewec's convention, negated
    rx, ry, rz = default_angles(Q.T)[0]
    return [*(float(v) for v in pose[:3]), -rx + 0.0, -ry + 0.0, -rz + 0.0]


def caspr_documents(robot: Robot, *, name: str | None = None,
                    pose: str = "home") -> dict[str, str]:
    """The CASPR model files of ``robot`` as text: file name -> XML.

    Parameters
    ----------
    robot : Robot
    name : str, optional
        The files' stem (``<name>_bodies.xml`` ...); default the robot's name made a file name.
    pose : str
        The named pose written as ``q_initial``; for ``"home"`` (the default) all zeros if the
        robot has no pose of that name.

    Raises
    ------
    CablewecError
        The robot has what CASPR's point-cable model files cannot hold: an external wrench, a
        wrench point apart from the centre of mass, or gravity other than 9.81 m/s^2 acting on
        its weight.
    """
    arguments.instance(robot, Robot, "robot", "cablewec.load_robot(path)")
    arguments.text(name, "name", optional=True)
    arguments.text(pose, "pose")
    _exportable(robot)
    stem = _stem(name if name is not None else robot.name)
    jtype = next(j for j, (m, p) in JOINT_TYPES.items() if (m, p) == (robot.model, robot.plane))
    if pose in robot.named_poses:
        home = np.asarray(robot.named_poses[pose], float)
    elif pose == "home":
        home = np.zeros(robot.pose_dim)
    else:
        known = ", ".join(robot.named_poses) or "none"
        raise CablewecError(f"no pose named {pose!r} in {robot.source or 'the robot'} (its "
                            f"named poses: {known})", field="pose")  # the caller's --pose
    q = _q(robot, home)
    n_lin = robot.dim
    lo = np.minimum(robot.anchors.min(axis=0), home[:n_lin])
    hi = np.maximum(robot.anchors.max(axis=0), home[:n_lin])
    n_ang = robot.pose_dim - n_lin
    q_min = [*lo, *([-math.pi] * n_ang)]
    q_max = [*hi, *([math.pi] * n_ang)]
    box_lo, box_hi = embed(robot, lo), embed(robot, hi)
    pad = 0.1 * max(float(np.max(box_hi - box_lo)), robot.length_scale)
    display = np.column_stack([box_lo - pad, box_hi + pad]).ravel()

    bodies = ET.Element("bodies_system")
    links = _sub(bodies, "links", display_range=" ".join(f"{v:.6g}" for v in display),
                 view_angle="0 90" if robot.planar else "-37 32")
    link = _sub(links, "link_rigid", num="1", name=_xml_text(robot.name))
    _sub(link, "joint", type=jtype, q_initial=_fmt(q), q_min=_fmt(q_min), q_max=_fmt(q_max))
    phys = _sub(link, "physical")
    _sub(phys, "mass", _fmt([robot.mass]))
    _sub(phys, "com_location", _fmt(embed(robot, robot.com)))
    _sub(phys, "end_location", "0.0 0.0 0.0")
    inertia = _sub(phys, "inertia", ref="com")
    inertia.append(ET.Comment(" not known to cablewec: set before a dynamics analysis "))
    for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"):
        _sub(inertia, k, "0.0")
    parent = _sub(link, "parent")
    _sub(parent, "num", "0")
    _sub(parent, "location", "0.0 0.0 0.0")

    cables = ET.Element("cables", default_cable_set="original")
    cset = _sub(cables, "cable_set", id="original")
    for i in range(robot.m):
        c = _sub(cset, "cable_ideal", name=f"cable {i + 1}", attachment_reference="joint")
        props = _sub(c, "properties")
        _sub(props, "force_min", _fmt([robot.t_min[i]]))
        _sub(props, "force_max", _fmt([robot.t_max[i]]))
        atts = _sub(c, "attachments")
        for link_num, point in (("0", robot.anchors[i]), ("1", robot.attachments[i])):
            a = _sub(atts, "attachment")
            _sub(a, "link", link_num)
            _sub(a, "location", _fmt(embed(robot, point)))

    trajectories = ET.Element("trajectories")
    trajectories.append(ET.Comment(" none: CASPR's model loader requires the file "))
    origin = f"written by cablewec from {robot.source}" if robot.source else "written by cablewec"
    bodies.insert(0, ET.Comment(f" {_xml_comment(origin)} "))
    cables.insert(0, ET.Comment(f" {_xml_comment(origin)} "))
    return {
        f"{stem}_bodies.xml": _document(bodies),
        f"{stem}_cables.xml": _document(
            cables, "<!DOCTYPE cables [\n  <!ATTLIST cable_set id ID #REQUIRED>\n]>"),
        f"{stem}_trajectories.xml": _document(trajectories),
    }


def _xml_text(text: str) -> str:
    """Text XML 1.0 can hold: control characters shown as ``?``."""
    return "".join(c if c.isprintable() else "?" for c in text)


def _xml_comment(text: str) -> str:
    """Text safe inside an XML comment (no ``--``, printable)."""
    return _xml_text(text).replace("--", "- -")


def write_caspr(robot: Robot, out_dir, *, name: str | None = None,
                pose: str = "home") -> CasprExport:
    """Write ``robot`` as CASPR model files into the directory ``out_dir`` (created if
    missing; its parent must exist), all or none (:func:`cablewec._base.atomic.output_transaction`).

    Parameters are those of :func:`caspr_documents`. Returns what was written and the line CASPR's
    ``models_list.csv`` needs (:class:`CasprExport`).
    """
    arguments.path(out_dir, "out_dir", "directory")
    docs = caspr_documents(robot, name=name, pose=pose)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise CablewecError("is not a directory", source=str(out))
    if not out.parent.is_dir():
        raise CablewecError(f"directory {str(out.parent)!r} does not exist", source=str(out))
    created = not out.exists()
    try:
        out.mkdir(exist_ok=True)
    except OSError as e:
        raise write_failed(out, e) from None
    try:
        with output_transaction():
            paths = tuple(atomic_write_bytes(out / fname, text.encode("utf-8"))
                          for fname, text in docs.items())
    except BaseException:
        if created:
            with contextlib.suppress(OSError):
                out.rmdir()
        raise
    stem = next(iter(docs)).removesuffix("_bodies.xml")
    kind = "planar" if robot.planar else "spatial"
    entry = (f"{stem},/SCDM/{kind}_manipulators/{stem}/,{stem}_bodies.xml,{stem}_cables.xml,"
             f"{stem}_trajectories.xml,{stem}_operational_spaces.xml")
    return CasprExport(paths=paths, models_list_entry=entry)
