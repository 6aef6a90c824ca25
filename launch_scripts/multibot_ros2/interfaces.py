"""Interface definitions from the venv's ament index (what `ros2 interface list|show` read)."""
import importlib
import os
import sys
from pathlib import Path

PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32",
              "uint32", "int64", "uint64", "string", "wstring", "duration", "time"}


def prefixes():
    paths = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    return paths or [sys.prefix]


def index():
    """{package: [relative interface files]} from share/ament_index/resource_index/rosidl_interfaces."""
    out = {}
    for prefix in prefixes():
        d = Path(prefix) / "share" / "ament_index" / "resource_index" / "rosidl_interfaces"
        if not d.is_dir():
            continue
        for f in sorted(d.iterdir()):
            out.setdefault(f.name, [l.strip() for l in f.read_text().splitlines() if l.strip()])
    return out


def listing(kind=None):
    """Type names (pkg/msg/Name ...), sorted, optionally only msg, srv or action."""
    names = set()
    for pkg, files in index().items():
        for rel in files:
            sub, _, fname = rel.partition("/")
            stem, ext = os.path.splitext(fname)
            if ext in (".msg", ".srv", ".action") and sub == ext[1:] and (kind is None or sub == kind):
                names.add(f"{pkg}/{sub}/{stem}")
    return sorted(names)


def definition_file(type_name):
    pkg, sub, name = normalise(type_name).split("/")
    for prefix in prefixes():
        f = Path(prefix) / "share" / pkg / sub / f"{name}.{sub}"
        if f.is_file():
            return f
    raise LookupError(f"unknown interface '{type_name}'")


def normalise(type_name):
    parts = type_name.split("/")
    if len(parts) == 2:  # pkg/Name: a message
        return f"{parts[0]}/msg/{parts[1]}"
    if len(parts) != 3:
        raise LookupError(f"invalid interface type '{type_name}' (use pkg/msg/Name)")
    return type_name


def _field_type(line, pkg):
    """The message type a definition line refers to (pkg/msg/Name), or None."""
    body = line.split("#", 1)[0].strip()
    if not body or "=" in body:  # blank, or a constant (always of a primitive type)
        return None
    t = body.split()[0]
    base = t.split("[", 1)[0].split("<", 1)[0]
    if base in PRIMITIVES:
        return None
    if base == "Header":
        return "std_msgs/msg/Header"
    return normalise(base if "/" in base else f"{pkg}/{base}")


def show(type_name, comments=True, depth=0):
    """The definition as ros2cli shows it: the file's text, each nested message type
    expanded below its field, indented by one tab per level (nested ones without comments)."""
    f = definition_file(type_name)
    pkg = normalise(type_name).split("/")[0]
    out = []
    for raw in f.read_text().splitlines():
        line = raw.rstrip()
        stripped = line.strip()
        if not comments and (not stripped or stripped.startswith("#")):
            continue
        if not comments and "#" in line:
            line = line.split("#", 1)[0].rstrip()
        out.append("\t" * depth + line)
        if stripped.startswith("---") or stripped.startswith("#") or not stripped:
            continue
        nested = _field_type(stripped, pkg)
        if nested:
            out.extend(show(nested, comments=False, depth=depth + 1).splitlines())
    return "\n".join(out)


def interface_class(type_name):
    pkg, sub, name = normalise(type_name).split("/")
    return getattr(importlib.import_module(f"{pkg}.{sub}"), name)
