"""Atomic file writes for everything the launcher writes (metrics, node lists, maps, plots,
parameters), as `common/files` (multibot-files) does for the nodes: a temporary file in the
same directory, fsync, rename over the target, fsync of the directory. A crash or a kill
leaves either the old file or the new one, never a torn one."""
import os
from pathlib import Path


def write_atomic(path, data):
    """Writes `data` (bytes or str, UTF-8) to `path` atomically."""
    path = Path(path)
    if isinstance(data, str):
        data = data.encode()
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    fd = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def save_figure(fig, path, **kwargs):
    """`fig.savefig` through `write_atomic` (the format from the file name)."""
    import io
    buf = io.BytesIO()
    fig.savefig(buf, format=Path(path).suffix.lstrip(".") or "png", **kwargs)
    write_atomic(path, buf.getvalue())
