"""The package's one atomic file writer, as the C tools' (policy-files' flock/atomic_file.h): the
new content goes to a unique temporary file beside the target, is flushed to disk, and is renamed
over the target only once it is whole, so a reader (or a crash) sees the old file or the new one,
never a part. Several writers of one path do not share a temporary name."""
import contextlib
import os
import tempfile


@contextlib.contextmanager
def atomic_path(path):
    """Yields a temporary path beside PATH to write; on success it is fsynced and renamed over
    PATH (and the folder fsynced); on an exception it is removed and PATH left as it was. The
    file gets the mode a plain open() would (0666 less the umask)."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        mask = os.umask(0)
        os.umask(mask)
        os.fchmod(fd, 0o666 & ~mask)
        os.close(fd)
        fd = -1
        yield tmp
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except BaseException:
        if fd >= 0:
            os.close(fd)
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


def write_text(path, text):
    """TEXT as the whole content of PATH, atomically (atomic_path)."""
    with atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
