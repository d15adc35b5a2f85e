"""The Python implementation: every message type round-trips, every defect is refused."""
import os
import struct
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import hfcp  # noqa: E402
from pattern import pattern, same_bits  # noqa: E402


def sample(type_, reply=False):
    return hfcp.Message(type_, reply=reply, window=42,
                        meta={"reason": "a line\nand a \\ backslash", "t": "0.1"},
                        arrays={"x": pattern(7, 2, 3, 1),
                                "index": np.arange(7, dtype=np.uint32),
                                "id": np.arange(7, dtype=np.uint64),
                                "f": np.full((7, 3), -1.5, dtype=np.float32),
                                "mask": np.arange(7, dtype=np.uint8)})


def error_of(frames):
    try:
        hfcp.decode(frames, "solver 'lbm'")
    except hfcp.ProtocolError as e:
        return str(e)
    return ""


class RoundTrip(unittest.TestCase):
    def test_every_type_bit_for_bit(self):
        for t in range(1, 10):
            for reply in (False, True):
                m = sample(t, reply)
                d = hfcp.decode(hfcp.encode(m))
                self.assertEqual((d.type, d.reply, d.window, d.item_count), (t, reply, 42, 7))
                self.assertEqual(d.meta, m.meta)
                self.assertEqual(list(d.arrays), list(m.arrays))
                for name in m.arrays:
                    self.assertTrue(same_bits(d.arrays[name], m.arrays[name]), name)


    def test_longer_header_of_a_later_minor_is_accepted(self):
        f = [bytes(x) for x in hfcp.encode(sample(hfcp.STEP))]
        f[0] = f[0][:12] + struct.pack("<I", 64) + f[0][16:] + bytes(16)
        d = hfcp.decode(f)
        self.assertTrue(same_bits(d.arrays["x"], pattern(7, 2, 3, 1)))


class Refused(unittest.TestCase):
    def test_values_no_state_has(self):
        # The decoders carry any value; a solver refuses NaN or inf in a state or a force.
        hfcp.require_finite("STEP", "force", np.zeros((3, 2)))
        hfcp.require_finite("STEP", "force", np.zeros((0, 2)))
        for values, item in ((np.array([[0.0, 0.0], [np.nan, 1.0]]), 1),
                             (np.array([[np.inf], [0.0]]), 0)):
            with self.assertRaises(hfcp.ProtocolError) as e:
                hfcp.require_finite("STEP", "force", values)
            self.assertEqual(str(e.exception), "STEP: force of item %d is not a finite number" % item)

    def frames(self):
        return [bytes(f) for f in hfcp.encode(sample(hfcp.STEP))]

    def test_wrong_magic(self):
        f = self.frames()
        f[0] = b"XFCP" + f[0][4:]
        self.assertIn("wrong magic", error_of(f))

    def test_another_major(self):
        f = self.frames()
        f[0] = f[0][:4] + struct.pack("<H", 2) + f[0][6:]
        with self.assertRaises(hfcp.VersionError):
            hfcp.decode(f)

    def test_unknown_type(self):
        f = self.frames()
        f[0] = f[0][:8] + struct.pack("<H", 77) + f[0][10:]
        self.assertIn("unknown message type 77", error_of(f))

    def test_header_shorter_than_its_size(self):
        f = self.frames()
        self.assertIn("header is 30 bytes", error_of([f[0][:30]] + f[1:]))
        f[0] = f[0][:12] + struct.pack("<I", 64) + f[0][16:]
        self.assertIn("declares header_size 64", error_of(f))

    def test_frame_count(self):
        self.assertIn("declares 8 frames, received 7", error_of(self.frames()[:-1]))

    def test_frame_size(self):
        f = self.frames()
        f[2] = b"t=1\n"
        self.assertIn("metadata frame is 4 bytes", error_of(f))

    def test_array_length(self):
        f = self.frames()
        f[3] = bytes(96)
        self.assertIn("frame is 96 bytes, item_count 7 x 2 x float64 needs 112", error_of(f))

    def test_oversized(self):
        f = self.frames()
        with self.assertRaisesRegex(hfcp.ProtocolError, "oversized"):
            hfcp.decode(f, "x", max_frame_bytes=64)

    def test_metadata_that_is_not_utf8(self):
        # PROTOCOL.md section 5: metadata is UTF-8 text.
        f = self.frames()
        f[2] = b"role=lbm\nname=caf\xe9\n"
        header = bytearray(f[0])
        struct.pack_into("<Q", header, 40, len(f[2]))
        f[0] = bytes(header)
        self.assertIn("metadata line 2 is not UTF-8 (byte 18 of the frame)", error_of(f))

    def test_numbers_in_any_other_form(self):
        # Section 5, as the C++ decoder reads them: float() and int() took "1_0", " 5 ", "infinity".
        m = hfcp.Message(hfcp.CONFIG)
        for good in ("1", "-2.5", "+.5", "1e-300", "nan"):
            m.meta["v"] = good
            m.number("v")
        for bad in ("", " 5", "5 ", "0x10", "inf", "infinity", "1_0", "1e", ".", "1e999"):
            m.meta["v"] = bad
            with self.assertRaises(hfcp.ProtocolError, msg=repr(bad)):
                m.number("v")
        for bad in (" 5", "1_0", "1.0", "99999999999999999999"):
            m.meta["v"] = bad
            with self.assertRaises(hfcp.ProtocolError, msg=repr(bad)):
                m.integer("v")

    def test_a_name_or_key_with_a_final_newline(self):
        # "$" matched before a final newline: the encoder wrote what its own decoder refused.
        with self.assertRaises(ValueError):
            hfcp.encode(hfcp.Message(hfcp.HELLO, meta={"role\n": "lbm"}))
        with self.assertRaises(ValueError):
            hfcp.encode(hfcp.Message(hfcp.STEP, arrays={"extra\n": np.zeros((1, 1))}))

    def test_missing_array_named(self):
        with self.assertRaisesRegex(hfcp.ProtocolError, "'force' is missing"):
            hfcp.Message(hfcp.RESULT).array("force", np.float64, 2)


if __name__ == "__main__":
    unittest.main()
