"""HFCP messages: header, manifest, metadata and arrays (PROTOCOL.md sections 2-6)."""
import math
import re
import struct

import numpy as np

MAJOR, MINOR = 1, 0
HEADER_SIZE = 48
ENTRY_SIZE = 32
MAX_FRAME_BYTES = 256 << 20
MAGIC = b"HFCP"
FLAG_REPLY = 1

HELLO, CONFIG, STATIC, STEP, RESULT, OUTPUT, CHECKPOINT, FINISH, ERROR = range(1, 10)
_TYPE_NAMES = {HELLO: "HELLO", CONFIG: "CONFIG", STATIC: "STATIC", STEP: "STEP",
               RESULT: "RESULT", OUTPUT: "OUTPUT", CHECKPOINT: "CHECKPOINT", FINISH: "FINISH",
               ERROR: "ERROR"}
# dtype code -> little-endian numpy dtype
DTYPES = {1: np.dtype("<f8"), 2: np.dtype("<f4"), 3: np.dtype("<i8"), 4: np.dtype("<i4"),
          5: np.dtype("<u8"), 6: np.dtype("<u4"), 7: np.dtype("u1")}
_CODES = {dt: code for code, dt in DTYPES.items()}
_HEADER = struct.Struct("<4sHHHHIQQIIQ")
# Matched whole (fullmatch): "$" would let a final newline through.
_NAME = re.compile(r"[a-z0-9_]{1,24}")
_KEY = re.compile(r"[a-z0-9_.]+")
# PROTOCOL.md section 5: numbers as %.17g writes them, integers as digits; nothing else.
_NUMBER = re.compile(r"[+-]?(?:nan|(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)")
_INTEGER = re.compile(r"[+-]?[0-9]+")


class ProtocolError(RuntimeError):
    """A message that breaks the protocol; the text names the peer, the message and the defect."""


class VersionError(ProtocolError):
    """The peer speaks another major version."""


def require_finite(label, name, values):
    """A value no physical state has (NaN, infinite) is the message at fault: a solver refuses it
    where the message is known (PROTOCOL.md section 9). The decoders carry any value."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0:
        return
    bad = np.flatnonzero(~np.isfinite(values.reshape(len(values), -1)).all(axis=1))
    if len(bad):
        raise ProtocolError("%s: %s of item %d is not a finite number" % (label, name, bad[0]))


def type_name(t):
    return _TYPE_NAMES.get(t, "type %d" % t)


class Message:
    """One message: type, flags, window, metadata (str -> str) and arrays (name -> 2-D ndarray)."""

    def __init__(self, type_, reply=False, window=0, meta=None, arrays=None):
        self.type = type_
        self.flags = FLAG_REPLY if reply else 0
        self.window = window
        self.major, self.minor = MAJOR, MINOR
        self.meta = dict(meta or {})
        self.arrays = {}
        self.item_count = 0
        for name, values in (arrays or {}).items():
            self.add_array(name, values)

    @property
    def reply(self):
        return bool(self.flags & FLAG_REPLY)

    @property
    def label(self):
        return type_name(self.type) + ("|REPLY" if self.reply else "")

    def add_array(self, name, values):
        """Adds an array of shape (item_count,) or (item_count, components)."""
        a = np.ascontiguousarray(values)
        if a.dtype.newbyteorder("<") not in _CODES:
            raise ValueError("array %r has unsupported dtype %s" % (name, a.dtype))
        a = a.astype(a.dtype.newbyteorder("<"), copy=False)
        if a.ndim == 1:
            a = a.reshape(-1, 1)
        if a.ndim != 2 or not 1 <= a.shape[1] <= 16:
            raise ValueError("array %r must be (items, 1..16 components)" % name)
        if not self.arrays:
            self.item_count = a.shape[0]
        elif a.shape[0] != self.item_count:
            raise ValueError("array %r has %d rows, item_count is %d" % (name, a.shape[0],
                                                                        self.item_count))
        self.arrays[name] = a

    def array(self, name, dtype, components):
        """The named array, shape (item_count, components); ProtocolError if absent or wrong."""
        if name not in self.arrays:
            raise ProtocolError("%s: required array %r is missing" % (self.label, name))
        a = self.arrays[name]
        if a.dtype != np.dtype(dtype).newbyteorder("<") or a.shape[1] != components:
            raise ProtocolError("%s: array %r is %s x%d, expected %s x%d" % (
                self.label, name, a.dtype, a.shape[1], np.dtype(dtype), components))
        return a

    def text(self, key):
        if key not in self.meta:
            raise ProtocolError("%s: required key %r is missing" % (self.label, key))
        return self.meta[key]

    def number(self, key):
        s = self.text(key)
        v = float(s) if _NUMBER.fullmatch(s) else math.inf
        if math.isinf(v):  # not decimal text, or past the largest double
            raise ProtocolError("%s: key %r = %r is not a number" % (self.label, key, s))
        return v

    def integer(self, key):
        s = self.text(key)
        if not _INTEGER.fullmatch(s) or not -2**63 <= int(s) < 2**63:
            raise ProtocolError("%s: key %r = %r is not an integer" % (self.label, key, s))
        return int(s)


def encode_meta(meta):
    lines = []
    for key in sorted(meta):
        if not _KEY.fullmatch(key):
            raise ValueError("metadata key %r is not [a-z0-9_.]+" % key)
        value = str(meta[key]).replace("\\", "\\\\").replace("\n", "\\n")
        lines.append("%s=%s\n" % (key, value))
    return "".join(lines).encode("utf-8")


def decode_meta(data):
    meta = {}
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data.count(b"\n", 0, e.start) + 1
        raise ProtocolError("metadata line %d is not UTF-8 (byte %d of the frame)" % (
            line, e.start + 1)) from None
    lines = text.split("\n")
    if lines[-1] == "":
        lines.pop()
    for n, line in enumerate(lines):
        where = "metadata line %d" % (n + 1)
        if "=" not in line:
            raise ProtocolError(where + " has no '='")
        key, raw = line.split("=", 1)
        if not _KEY.fullmatch(key):
            raise ProtocolError("%s: key %r is not [a-z0-9_.]+" % (where, key))
        value, i = [], 0
        while i < len(raw):
            c = raw[i]
            if c == "\\":
                if i + 1 == len(raw):
                    raise ProtocolError(where + ": value ends in a lone backslash")
                e = raw[i + 1]
                if e not in "n\\":
                    raise ProtocolError(where + ": unknown escape '\\%s'" % e)
                value.append("\n" if e == "n" else "\\")
                i += 2
            else:
                value.append(c)
                i += 1
        if key in meta:
            raise ProtocolError("%s: key %r repeated" % (where, key))
        meta[key] = "".join(value)
    return meta


def encode(msg):
    """The frames (list of bytes-like) of a message."""
    meta = encode_meta(msg.meta)
    manifest = bytearray()
    for name, a in msg.arrays.items():
        if not _NAME.fullmatch(name):
            raise ValueError("array name %r is not [a-z0-9_]{1,24}" % name)
        manifest += struct.pack("<24sBB6x", name.encode("ascii"), _CODES[a.dtype], a.shape[1])
    header = _HEADER.pack(MAGIC, msg.major, msg.minor, msg.type, msg.flags, HEADER_SIZE,
                          msg.window, msg.item_count, 3 + len(msg.arrays), 0, len(meta))
    return [header, bytes(manifest), meta] + [a.tobytes() if a.size == 0 else memoryview(a).cast("B")
                                              for a in msg.arrays.values()]


def decode(frames, peer="the orchestrator", max_frame_bytes=MAX_FRAME_BYTES):
    """A Message from a list of frames (bytes-like); every size is checked before it is read."""
    frm = "message from " + peer
    frames = [memoryview(f).cast("B") if not isinstance(f, bytes) else f for f in frames]
    if not frames:
        raise ProtocolError(frm + ": no frames")
    for i, f in enumerate(frames):
        if len(f) > max_frame_bytes:
            raise ProtocolError("%s: frame %d is oversized (%d bytes, limit %d)" % (
                frm, i, len(f), max_frame_bytes))
    h = bytes(frames[0])
    if len(h) < HEADER_SIZE:
        raise ProtocolError("%s: header is %d bytes, shorter than the %d of HFCP %d.x" % (
            frm, len(h), HEADER_SIZE, MAJOR))
    (magic, major, minor, type_, flags, header_size, window, items, frame_count, _,
     meta_size) = _HEADER.unpack_from(h)
    if magic != MAGIC:
        raise ProtocolError(frm + ": wrong magic (not an HFCP message)")
    if header_size < HEADER_SIZE or len(h) < header_size:
        raise ProtocolError("%s: header is %d bytes but declares header_size %d" % (
            frm, len(h), header_size))
    if major != MAJOR:
        raise VersionError("%s: protocol version %d.%d is not compatible with ours, %d.%d "
                           "(majors differ)" % (frm, major, minor, MAJOR, MINOR))
    if type_ not in _TYPE_NAMES:
        raise ProtocolError("%s: unknown message type %d" % (frm, type_))
    msg = Message(type_, bool(flags & FLAG_REPLY), window)
    msg.flags, msg.major, msg.minor, msg.item_count = flags, major, minor, items
    what = "%s, %s" % (frm, msg.label)
    if frame_count < 3 or frame_count != len(frames):
        raise ProtocolError("%s: header declares %d frames, received %d" % (
            what, frame_count, len(frames)))
    n = frame_count - 3
    if len(frames[1]) != ENTRY_SIZE * n:
        raise ProtocolError("%s: manifest frame is %d bytes, %d arrays need %d" % (
            what, len(frames[1]), n, ENTRY_SIZE * n))
    if len(frames[2]) != meta_size:
        raise ProtocolError("%s: metadata frame is %d bytes, header declares %d" % (
            what, len(frames[2]), meta_size))
    try:
        msg.meta = decode_meta(bytes(frames[2]))
    except ProtocolError as e:
        raise ProtocolError("%s: %s" % (what, e)) from None
    manifest = bytes(frames[1])
    for j in range(n):
        raw, code, comps = struct.unpack_from("<24sBB", manifest, ENTRY_SIZE * j)
        name = raw.split(b"\0", 1)[0].decode("ascii", "replace")
        arr = "%s: array %d %r" % (what, j, name)
        if not _NAME.fullmatch(name):
            raise ProtocolError(arr + ": name is not [a-z0-9_]{1,24}")
        if name in msg.arrays:
            raise ProtocolError(arr + ": name repeated")
        if code not in DTYPES:
            raise ProtocolError("%s: unknown dtype %d" % (arr, code))
        if not 1 <= comps <= 16:
            raise ProtocolError("%s: %d components, allowed 1 to 16" % (arr, comps))
        dt = DTYPES[code]
        expected = items * comps * dt.itemsize
        if len(frames[3 + j]) != expected:
            raise ProtocolError("%s: frame is %d bytes, item_count %d x %d x %s needs %d" % (
                arr, len(frames[3 + j]), items, comps, dt.name, expected))
        msg.arrays[name] = np.frombuffer(frames[3 + j], dtype=dt).reshape(items, comps).copy()
    return msg
