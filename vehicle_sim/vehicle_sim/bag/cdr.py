"""Fast CDR serialization for messages whose layout does not change between publishes.

Building a rclpy message object and serializing it costs 10-40 us per message in
Python (every field assignment is a checked property; arrays become numpy arrays).
The simulator publishes the same few message types at fixed layouts (the frame ids,
joint names and sequence lengths never change), so each topic gets a
:class:`Template`: the message's CDR encoding (XCDR1, little endian, the 4-byte
encapsulation header ``00 01 00 00`` that rmw_fastrtps writes) compiled once into one
``struct.Struct`` in which every primitive field is a slot. A publish fills the numeric
slots and packs them in one C call; the bytes go to ``Publisher.publish(bytes)`` (and to
any in-process tap, e.g. a recorder) -- each message is serialized exactly once.

``vehicle_sim.ros.serialization.RclpyTemplate.check()`` deserializes the template's output
with rclpy and compares it with the equivalent message object; the node runs it once per
topic at start-up and falls back to message objects if they differ (for instance after an
rmw change), so a layout bug can never go out on the wire. This module itself needs no
rclpy: a sample is any rosidl-generated message object. Padding bytes are zero (Fast CDR
leaves them uninitialised), so equal messages always serialize to equal bytes -- which is
what makes lockstep runs comparable bit for bit.

CDR rules used (OMG CDR / XCDR1, as Fast CDR encodes ROS 2 messages): primitives are
aligned to their size (8-byte types to 8) relative to the byte after the encapsulation
header; a string is a uint32 length (including the terminating NUL), the bytes and
the NUL; a sequence is a uint32 element count and the elements; a fixed array is its
elements; a nested message is its fields in order, with no padding of its own.
"""

from __future__ import annotations

import struct

_BASIC = {  # rosidl basic type -> (struct code, size)
    "boolean": ("?", 1), "octet": ("B", 1), "char": ("B", 1), "uint8": ("B", 1), "int8": ("b", 1),
    "int16": ("h", 2), "uint16": ("H", 2), "int32": ("i", 4), "uint32": ("I", 4),
    "int64": ("q", 8), "uint64": ("Q", 8), "float": ("f", 4), "double": ("d", 8),
}
_NUMPY = {"?": "?", "B": "u1", "b": "i1", "h": "<i2", "H": "<u2", "i": "<i4", "I": "<u4", "q": "<i8",
          "Q": "<u8", "f": "<f4", "d": "<f8"}    # struct code -> numpy dtype
ENCAPSULATION = b"\x00\x01\x00\x00"   # CDR_LE, options 0


class LayoutError(TypeError):
    pass


class Template:
    """The fixed CDR layout of one message instance (its strings and sequence lengths).

    ``fields`` lists the dotted paths of every primitive slot, e.g.
    ``pose.pose.position.x``, ``corners[2].vertical_load``, ``position[0]``.
    ``packer(paths)`` returns ``pack(*values) -> bytes`` that writes ``values`` into those
    slots (all other slots keep the sample's values); ``data`` is the sample's encoding and
    ``offsets[path]`` = (byte offset in it, numpy dtype) of a slot, for filling many
    messages column-wise.
    """

    def __init__(self, sample):
        from rosidl_parser import definition as D

        self._D = D
        self.msg_type = type(sample)
        self.sample = sample
        self._fmt = ["<4s"]
        self._values = [ENCAPSULATION]
        self.fields: list[str] = []
        self.offsets: dict[str, tuple[int, str]] = {}
        self._slot: dict[str, int] = {}
        self._pos = 0
        self._walk(sample, "")
        self.struct = struct.Struct("".join(self._fmt))
        self.size = self.struct.size
        self.data = self.struct.pack(*self._values)

    # ---- layout
    def _align(self, n):
        pad = (-self._pos) % n
        if pad:
            self._fmt.append(f"{pad}x")
            self._pos += pad

    def _prim(self, typename, value, path):
        try:
            code, size = _BASIC[typename]
        except KeyError:
            raise LayoutError(f"{path}: type {typename!r} not supported") from None
        self._align(size)
        self._fmt.append(code)
        self.offsets[path] = (len(ENCAPSULATION) + self._pos, _NUMPY[code])
        self._slot[path] = len(self._values)
        self.fields.append(path)
        self._values.append(value)
        self._pos += size

    def _const_u32(self, n):
        self._align(4)
        self._fmt.append("I")
        self._values.append(n)
        self._pos += 4

    def _string(self, value):
        b = value.encode("utf-8") + b"\x00"
        self._const_u32(len(b))
        self._fmt.append(f"{len(b)}s")
        self._values.append(b)
        self._pos += len(b)

    def _item(self, t, value, path):
        D = self._D
        if isinstance(t, D.BasicType):
            v = value
            if hasattr(v, "item"):
                v = v.item()
            elif isinstance(v, bytes) and len(v) == 1:      # rosidl 'byte' (octet) fields hold b"\x01"
                v = v[0]
            self._prim(t.typename, v, path)
        elif isinstance(t, D.AbstractString):
            if isinstance(t, D.AbstractWString):
                raise LayoutError(f"{path}: wstring not supported")
            self._string(value)
        elif isinstance(t, D.NamespacedType):
            self._walk(value, path + ".")
        elif isinstance(t, D.AbstractNestedType):
            items = list(value)
            if isinstance(t, D.AbstractSequence):
                self._const_u32(len(items))
            elif len(items) != t.size:
                raise LayoutError(f"{path}: array of {t.size} has {len(items)} items")
            for i, v in enumerate(items):
                self._item(t.value_type, v, f"{path}[{i}]")
        else:
            raise LayoutError(f"{path}: unsupported type {t!r}")

    def _walk(self, msg, prefix):
        cls = type(msg)
        for name, t in zip(cls.get_fields_and_field_types(), cls.SLOT_TYPES):
            self._item(t, getattr(msg, name), prefix + name)

    # ---- packing
    def packer(self, paths):
        """``pack(*values) -> bytes`` for the given slot paths, in that order."""
        missing = [p for p in paths if p not in self._slot]
        if missing:
            raise LayoutError(f"{self.msg_type.__name__}: no field(s) {missing}")
        idx = [self._slot[p] for p in paths]
        base = list(self._values)
        pack = self.struct.pack
        n = len(idx)

        if idx == list(range(idx[0], idx[0] + n)) if n else False:
            lo, hi = idx[0], idx[0] + n

            def pack_contiguous(*values):
                v = base[:]
                v[lo:hi] = values
                return pack(*v)
            return pack_contiguous

        pairs = tuple(idx)

        def pack_slots(*values):
            v = base[:]
            for i, x in zip(pairs, values):
                v[i] = x
            return pack(*v)
        return pack_slots

    def pack_all(self, values):
        """Bytes for a full list of slot values (``len(fields)``, in ``fields`` order)."""
        v = list(self._values)
        for p, x in zip(self.fields, values):
            v[self._slot[p]] = x
        return self.struct.pack(*v)


def serialize(msg):
    """The CDR bytes of any message of supported types, padding zeroed (for messages
    published once or rarely, e.g. /tf_static and diagnostics: rclpy's serializer leaves
    the padding uninitialised, so equal messages would not give equal bytes)."""
    return Template(msg).data


def _path_parts(path):
    """``a.b[2].c`` -> ["a", "b", 2, "c"]: attribute names and sequence indices."""
    return [int(p) if p.isdigit() else p for p in path.replace("]", "").replace("[", ".").split(".")]


def get_path(msg, path):
    """The value at ``a.b[2].c`` of a message object."""
    obj = msg
    for p in _path_parts(path):
        obj = obj[p] if isinstance(p, int) else getattr(obj, p)
    return obj


def _set_path(msg, path, value):
    """Set ``a.b[2].c`` on a message object (a field's value converted to its type)."""
    *head, last = _path_parts(path)
    obj = msg
    for p in head:
        obj = obj[p] if isinstance(p, int) else getattr(obj, p)
    if isinstance(last, int):
        obj[last] = value
        return
    cur = getattr(obj, last)
    if isinstance(cur, bool):
        value = bool(value)
    elif isinstance(cur, int):
        value = int(value)
    elif isinstance(cur, float):
        value = float(value)
    setattr(obj, last, value)


# ----------------------------------------------------------------------------- fast readers
#
# Readers of the few fields a controller needs, straight from the CDR bytes (a raw
# subscription), without building rclpy message objects (~70 us for an Odometry with its
# two covariance arrays). Strings (frame ids) may have any length; offsets follow the
# alignment rules above. ``tests/ros/test_cdr.py`` checks them against rclpy.

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_D7 = struct.Struct("<7d")
_D6 = struct.Struct("<6d")


def _skip_string(data, o):
    o += (-(o - 4)) % 4
    n = _U32.unpack_from(data, o)[0]
    return o + 4 + n


def _align(o, n):
    return o + (-(o - 4)) % n


def read_odometry(data):
    """(stamp_ns, (px, py, pz), (qx, qy, qz, qw), (vx, vy, vz), (wx, wy, wz)) of a
    serialized nav_msgs/Odometry."""
    sec, nsec = _STAMP.unpack_from(data, 4)
    o = _skip_string(data, 12)          # header.frame_id
    o = _skip_string(data, o)           # child_frame_id
    o = _align(o, 8)
    p = _D7.unpack_from(data, o)
    o += 56 + 36 * 8                    # pose.pose, pose.covariance
    t = _D6.unpack_from(data, o)
    return sec * 1_000_000_000 + nsec, p[0:3], p[3:7], t[0:3], t[3:6]


_PT = struct.Struct("<ddb")


def read_powertrain(data):
    """(stamp_ns, engine_speed, engine_torque, gear) of a serialized
    vehicle_sim_msgs/PowertrainState."""
    sec, nsec = _STAMP.unpack_from(data, 4)
    o = _align(_skip_string(data, 12), 8)
    w, tq, gear = _PT.unpack_from(data, o)
    return sec * 1_000_000_000 + nsec, w, tq, gear


def read_stamp(data):
    """Header stamp (ns) of any serialized message that starts with a std_msgs/Header."""
    sec, nsec = _STAMP.unpack_from(data, 4)
    return sec * 1_000_000_000 + nsec
