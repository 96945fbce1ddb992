"""The one reader of a policy table's header in Python (docs/table-format.md): magic number,
format version, header size, file size and CRC-32 checked, as the runtime's flock_table_open()
checks them, before any field is used. The constants come from flock.table_format, which the
build makes from runtime/include/flock/table_format.h."""
import math
import struct
import zlib

from flock import cli

try:
    from flock import table_format as tf
except ImportError:  # pragma: no cover - only outside a build tree
    tf = None

MAX_TABLE_BYTES = 2**31
AXES = 6


class TableError(cli.Refusal):
    """A file that is not a valid policy table; the message is one line."""


class Axis:
    """One grid axis as the header stores it: float32 first and step (rad or m), count, wraps."""

    def __init__(self, first, step, count, wraps):
        self.first, self.step, self.count, self.wraps = first, step, count, wraps

    def zero_index(self):
        """The index of the value 0 on a command axis (first / step is an integer there)."""
        return int(round(-self.first / self.step))


class Header:
    def __init__(self, data):
        u32 = lambda off: struct.unpack_from("<I", data, off)[0]  # noqa: E731
        self.format_version = u32(tf.OFF_FORMAT_VERSION)
        self.header_bytes = u32(tf.OFF_HEADER_BYTES)
        self.file_bytes = u32(tf.OFF_FILE_BYTES)
        self.codec = u32(tf.OFF_CODEC)
        self.axes = [Axis(*struct.unpack_from("<ffII", data, tf.OFF_GRID + k * tf.GRID_AXIS_BYTES))
                     for k in range(AXES)]

    def command_degrees(self):
        """The command set (axis z6) in degrees: the table's integers times its step, so that
        wings level is exactly 0 (not the float32 first plus i steps)."""
        z = self.axes[AXES - 1]
        step = math.degrees(z.step)
        return [(i - z.zero_index()) * step for i in range(z.count)]


def read_header(data, what):
    """The header of the table in data (the whole file), checked; TableError if not a table."""
    if tf is None:
        raise TableError("flock.table_format is missing (it is made at build time): run the build tree's program",
                         cli.EXIT_IO)
    n = len(data)
    if n < tf.HEADER_BYTES + tf.CRC_BYTES or bytes(data[:tf.MAGIC_BYTES]) != tf.MAGIC:
        raise TableError("%s: not a flock policy table (no magic number or shorter than its header)" % what)
    h = Header(data)
    if h.format_version != tf.FORMAT_VERSION or h.header_bytes != tf.HEADER_BYTES:
        raise TableError("%s: table format version %d (header %d bytes); this program reads version %d"
                         % (what, h.format_version, h.header_bytes, tf.FORMAT_VERSION))
    if h.file_bytes != n:
        raise TableError("%s: %d bytes, but the header says %d (truncated or extended)" % (what, n, h.file_bytes))
    stored = struct.unpack_from("<I", data, n - tf.CRC_BYTES)[0]
    if zlib.crc32(bytes(data[:n - tf.CRC_BYTES])) != stored:
        raise TableError("%s: CRC-32 mismatch (the file is damaged)" % what)
    return h


def read_header_file(path, what=None):
    """read_header of a file; TableError (bad input) if it cannot be read."""
    what = what or "table '%s'" % path
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_TABLE_BYTES + 1)
    except OSError as e:
        raise TableError("%s: %s" % (what, e.strerror)) from None
    if len(data) > MAX_TABLE_BYTES:
        raise TableError("%s: larger than %d bytes" % (what, MAX_TABLE_BYTES))
    return read_header(data, what)
