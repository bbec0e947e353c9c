"""Robots from CASPR model files (the bodies and cables XML of the CASPR platform).

CASPR describes a single-link cable robot in two files: ``<name>_bodies.xml`` (one
``link_rigid`` with a ``SPATIAL_EULER_XYZ`` joint, given as ``<joint type=…>`` with its
``q_initial``, or in older files as ``<joint_type>`` with none, mass, centre of mass
``com_location``, and the inertia about the centre of mass) and ``<name>_cables.xml`` (for
each ``cable_ideal`` its ``force_min`` / ``force_max`` and two attachments: on link 0, the base,
in world coordinates, and on link 1, the platform, in the joint frame when
``attachment_reference="joint"`` or in the centre-of-mass frame when ``"com"``). A cable set
holding anything else (a spring or variable-stiffness cable, a rotating pulley, a cable routed
through via points) is refused with the element named: read as ideal two-point cables, those
would be another robot.

Mapping to cablerobot's conventions:

* CASPR's z axis points up and gravity is −z: the robot gets ``gravity = [0, 0, −9.81]``.
* Attachments are moved to the centre of mass (cablerobot's body frame, axes parallel to the
  joint frame); ``com_location`` is kept as :attr:`~cablerobot.robot.Robot.com_offset`.
* CASPR's joint coordinates ``q = [x, y, z, a, b, g]`` rotate ``R = Rx(a) Ry(b) Rz(g)``;
  cablerobot's pose is the centre of mass with ``R = Rz(φ) Ry(θ) Rx(ψ)``. :func:`pose_from_caspr`
  converts (the same rotation matrix, other angles), and ``q_initial`` becomes ``home_pose``.
* CASPR files carry no drums or motors: the loader takes them as arguments, with the defaults
  of :data:`DEFAULT_DRUMS` (only what the regulator and the torque log need; the torque
  envelope of a file without motors is not a real motor's).
"""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .core.rotation import euler_from_matrix
from .errors import ConfigError
from .robot import Robot
from .robot_checks import checked_inertia
from .validation import as_float

#: drum and motor values used where a CASPR file has none (SI units); the stall torque
#: defaults to twice the largest tension times the drum radius
DEFAULT_DRUMS = {"radius": 0.05, "inertia": 0.0, "viscous_friction": 0.0, "no_load_speed": 100.0}
GRAVITY = 9.81


def is_caspr(path):
    """True if ``path`` names a CASPR model: a ``*_bodies.xml`` / ``*_cables.xml`` file, or a
    folder holding one of each."""
    p = Path(path)
    if p.is_dir():
        return bool(list(p.glob("*_bodies.xml"))) and bool(list(p.glob("*_cables.xml")))
    return p.suffix == ".xml" and (p.name.endswith("_bodies.xml") or p.name.endswith("_cables.xml"))


def _pair(path):
    """The bodies and cables files of a CASPR model named by either file or its folder."""
    p = Path(path)
    if p.is_dir():
        bodies, cables = sorted(p.glob("*_bodies.xml")), sorted(p.glob("*_cables.xml"))
        if len(bodies) != 1 or len(cables) != 1:
            raise ConfigError(f"{p}: expected one *_bodies.xml and one *_cables.xml in the folder")
        return bodies[0], cables[0]
    stem = p.name.removesuffix("_bodies.xml").removesuffix("_cables.xml")
    bodies, cables = p.with_name(f"{stem}_bodies.xml"), p.with_name(f"{stem}_cables.xml")
    for f in (bodies, cables):
        if not f.is_file():
            raise ConfigError(f"{p}: the CASPR model needs {f.name} beside it")
    return bodies, cables


def _parse(path):
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ConfigError(f"{path}: not a readable XML file ({exc})") from exc


def _numbers(elem, where, count):
    if elem is None or elem.text is None:
        raise ConfigError(f"{where}: missing")
    what = "1 number" if count == 1 else f"{count} numbers"
    try:
        vals = [float(x) for x in elem.text.split()]
    except ValueError as exc:
        raise ConfigError(f"{where}: expected {what}, got {elem.text!r}") from exc
    if len(vals) != count or not np.all(np.isfinite(vals)):
        raise ConfigError(f"{where}: expected {what.replace('number', 'finite number')}, "
                          f"got {elem.text!r}")  # fmt: skip
    return np.array(vals)


def _link(root, where):
    links = root.findall(".//link_rigid")
    if len(links) != 1:
        raise ConfigError(f"{where}: cablerobot reads single-body robots; found {len(links)} links")
    link = links[0]
    joint = link.find("joint")
    legacy = link.find("joint_type")  # older CASPR files: <joint_type>, no q_initial
    if joint is not None:
        got = joint.get("type")
    else:
        got = None if legacy is None or legacy.text is None else legacy.text.strip()
    if got != "SPATIAL_EULER_XYZ":
        raise ConfigError(f"{where}: joint type must be SPATIAL_EULER_XYZ, got {got!r}")
    phys = link.find("physical")
    if phys is None:
        raise ConfigError(f"{where}: link_rigid/physical missing")
    mass = _numbers(phys.find("mass"), f"{where}: physical/mass", 1)[0]
    com = _numbers(phys.find("com_location"), f"{where}: physical/com_location", 3)
    inertia_el = phys.find("inertia")
    if inertia_el is None:
        raise ConfigError(f"{where}: physical/inertia missing")
    if inertia_el.get("ref", "com") != "com":
        raise ConfigError(f"{where}: inertia ref must be 'com', got {inertia_el.get('ref')!r}")
    c = {k: _numbers(inertia_el.find(k), f"{where}: inertia/{k}", 1)[0]
         for k in ("Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz")}  # fmt: skip
    inertia = np.array([[c["Ixx"], c["Ixy"], c["Ixz"]], [c["Ixy"], c["Iyy"], c["Iyz"]],
                        [c["Ixz"], c["Iyz"], c["Izz"]]])  # fmt: skip
    q0 = None if joint is None else joint.get("q_initial")
    q_initial = np.zeros(6) if q0 is None else np.array([float(x) for x in q0.split()])
    if q_initial.shape != (6,):
        raise ConfigError(f"{where}: joint q_initial must have 6 numbers, got {q0!r}")
    return link.get("name", ""), mass, com, inertia, q_initial


def _cables(root, where, cable_set):
    sets = root.findall("cable_set")
    wanted = cable_set or root.get("default_cable_set")
    chosen = [s for s in sets if s.get("id") == wanted] if wanted else sets[:1]
    if not chosen:
        ids = [s.get("id") for s in sets]
        raise ConfigError(f"{where}: no cable_set {wanted!r} (the file has {ids})")
    cables = list(chosen[0])  # every element of the set (ElementTree drops the comments)
    if not cables:
        raise ConfigError(f"{where}: cable_set {wanted!r} has no cable_ideal")
    anchors, attach, lo, hi, refs = [], [], [], [], []
    for k, cab in enumerate(cables):
        label = f"{where}: cable {k + 1} ({cab.get('name', '')})"
        if cab.tag != "cable_ideal":
            # a spring or variable-stiffness cable read as an ideal one, or left out, would
            # be another robot than the file's
            raise ConfigError(f"{label}: only cable_ideal cables are read, got <{cab.tag}>")
        ends = {}
        for att in cab.findall("attachments/*"):
            if att.tag != "attachment":
                raise ConfigError(f"{label}: only fixed attachments are read (an anchor point on "
                                  f"link 0, an attachment on link 1), got <{att.tag}>")  # fmt: skip
            link = att.find("link")
            if link is None or link.text is None or link.text.strip() not in {"0", "1"}:
                raise ConfigError(f"{label}: attachment link must be 0 (base) or 1 (platform)")
            if link.text.strip() in ends:
                # a cable routed through via points: its length is not the one segment's
                raise ConfigError(f"{label}: more than one attachment on link "
                                  f"{link.text.strip()} (via points are not read); needs one "
                                  f"on link 0 and one on link 1")  # fmt: skip
            ends[link.text.strip()] = _numbers(att.find("location"), f"{label}: location", 3)
        if set(ends) != {"0", "1"}:
            raise ConfigError(f"{label}: needs one attachment on link 0 and one on link 1, "
                              f"got links {sorted(ends)}")  # fmt: skip
        props = cab.find("properties")
        fmin = _numbers(None if props is None else props.find("force_min"),
                        f"{label}: force_min", 1)[0]  # fmt: skip
        fmax = _numbers(None if props is None else props.find("force_max"),
                        f"{label}: force_max", 1)[0]  # fmt: skip
        anchors.append(ends["0"])
        attach.append(ends["1"])
        lo.append(fmin)
        hi.append(fmax)
        refs.append(cab.get("attachment_reference", "joint"))
    if set(refs) - {"joint", "com"}:
        raise ConfigError(f"{where}: attachment_reference must be 'joint' or 'com', got {refs}")
    return np.array(anchors), np.array(attach), np.array(lo), np.array(hi), refs, wanted


def caspr_rotation(a, b, g):
    """CASPR's ``SPATIAL_EULER_XYZ`` rotation ``R = Rx(a) Ry(b) Rz(g)``."""
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    Rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    Ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    Rz = np.array([[cg, -sg, 0], [sg, cg, 0], [0, 0, 1]])
    return Rx @ Ry @ Rz


def pose_from_caspr(q, com_offset):
    """cablerobot's pose of the centre of mass from CASPR joint coordinates ``q``.

    Parameters
    ----------
    q : array_like, shape (6,)
        ``[x, y, z, a, b, g]``: joint-frame origin [m] and XYZ Euler angles [rad].
    com_offset : array_like, shape (3,)
        Centre of mass in the joint frame [m].
    """
    q = np.asarray(q, float)
    R = caspr_rotation(*q[3:6])
    return np.concatenate([q[:3] + R @ np.asarray(com_offset, float), euler_from_matrix(R)])


def load_caspr(path, cable_set=None, drums=None, name=None):
    """A :class:`~cablerobot.robot.Robot` from a CASPR model (either XML file, or its folder).

    Parameters
    ----------
    path : str or Path
    cable_set : str, optional
        The ``cable_set`` id; default the file's ``default_cable_set``.
    drums : dict, optional
        ``radius``, ``inertia``, ``viscous_friction``, ``stall_torque``, ``no_load_speed``
        (one number for all cables or one each), over :data:`DEFAULT_DRUMS`.
    name : str, optional
        Robot name; default the bodies file's stem.

    Raises
    ------
    ConfigError
        Missing file, unreadable XML, several links, another joint type, a cable without
        both attachments or force limits, a bad number; the file and element are named.
    """
    bodies_path, cables_path = _pair(path)
    title, mass, com, inertia, q_initial = _link(_parse(bodies_path), str(bodies_path))
    anchors, attach, lo, hi, refs, set_id = _cables(_parse(cables_path), str(cables_path),
                                                    cable_set)  # fmt: skip
    body = np.array([b - com if ref == "joint" else b for b, ref in zip(attach, refs, strict=True)])
    d = {**DEFAULT_DRUMS, **(drums or {})}
    unknown = set(d) - {*DEFAULT_DRUMS, "stall_torque"}
    if unknown:
        raise ConfigError(f"drums: unknown key(s) {sorted(unknown)}")
    r = np.broadcast_to(np.asarray(d["radius"], float), (len(anchors),))
    stall = d.get("stall_torque", 2.0 * np.where(np.isfinite(hi), hi, 1e4) * r)
    try:
        # the platform's own fields, checked here so that their errors name the bodies file
        as_float(mass, "mass", positive=True)
        checked_inertia(inertia)
    except ConfigError as exc:
        raise ConfigError(f"{bodies_path}: {exc}") from exc
    try:
        return Robot(
            anchors=anchors,
            attachments=body,
            mass=mass,
            inertia=inertia,
            gravity=[0.0, 0.0, -GRAVITY],
            drum_radius=r,
            drum_inertia=np.broadcast_to(np.asarray(d["inertia"], float), r.shape),
            viscous_friction=np.broadcast_to(np.asarray(d["viscous_friction"], float), r.shape),
            stall_torque=np.broadcast_to(np.asarray(stall, float), r.shape),
            no_load_speed=np.broadcast_to(np.asarray(d["no_load_speed"], float), r.shape),
            ee_radius=float(np.linalg.norm(body, axis=1).max()),
            home_pose=pose_from_caspr(q_initial, com),
            t_min=lo,
            t_max=hi,
            com_offset=com,
            name=name or bodies_path.name.removesuffix("_bodies.xml"),
            description=f"{title} (CASPR model {bodies_path.name}, cable set {set_id!r})",
        )
    except ConfigError as exc:
        raise ConfigError(f"{cables_path}: {exc}") from exc
