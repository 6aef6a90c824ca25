"""Messages to and from YAML the way ros2cli does it (rosidl_runtime_py's `message_to_yaml`,
`message_to_ordereddict` and `set_message_fields`, which have no wheel here), so that scripts
written against `ros2 topic echo` / `ros2 topic pub` / `ros2 service call` work unchanged."""
import array
import sys
from collections import OrderedDict

import yaml

from . import interfaces

try:
    import numpy
except ImportError:  # pragma: no cover (rclpy needs numpy; kept optional for the converters)
    numpy = None


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(OrderedDict, lambda d, data: d.represent_mapping("tag:yaml.org,2002:map", data.items()))


def _is_message(value):
    return hasattr(value, "get_fields_and_field_types")


def _convert_value(value, truncate_length=None, no_arr=False, no_str=False):
    if isinstance(value, bytes):
        chars = value if truncate_length is None else value[:truncate_length]
        value = "".join(chr(c) for c in chars) + ("..." if truncate_length is not None and len(value) > truncate_length else "")
    elif isinstance(value, str):
        if no_str:
            value = f"<string length: <{len(value)}>>"
        elif truncate_length is not None and len(value) > truncate_length:
            value = value[:truncate_length] + "..."
    elif isinstance(value, (array.array, list, tuple)) or (numpy is not None and isinstance(value, numpy.ndarray)):
        if no_arr and value is not None and not (isinstance(value, (list, tuple)) and value and _is_message(value[0])):
            if isinstance(value, array.array):
                return f"<array type: {value.typecode}, length: {len(value)}>"
            if numpy is not None and isinstance(value, numpy.ndarray):
                return f"<array type: {value.dtype}, shape: {value.shape}>"
            return f"<sequence type: {type(value[0]).__name__ if len(value) else 'unknown'}, length: {len(value)}>"
        items = list(value)
        cut = truncate_length is not None and len(items) > truncate_length
        if cut:
            items = items[:truncate_length]
        value = [_convert_value(v, truncate_length, no_arr, no_str) for v in items] + (["..."] if cut else [])
    elif isinstance(value, dict):
        value = OrderedDict((k, _convert_value(v, truncate_length, no_arr, no_str)) for k, v in value.items())
    elif _is_message(value):
        value = message_to_ordereddict(value, truncate_length, no_arr, no_str)
    elif numpy is not None and isinstance(value, numpy.generic):
        value = value.item()
    return value


def message_to_ordereddict(msg, truncate_length=None, no_arr=False, no_str=False):
    """Field name -> converted value, in the message's field order."""
    return OrderedDict((name, _convert_value(getattr(msg, name), truncate_length, no_arr, no_str))
                       for name in msg.get_fields_and_field_types())


def to_yaml(value, truncate_length=None, no_arr=False, no_str=False, flow_style=False):
    """`message_to_yaml` for a message; any other value (a field picked with --field) as
    ros2cli prints it."""
    data = message_to_ordereddict(value, truncate_length, no_arr, no_str) if _is_message(value) else \
        _convert_value(value, truncate_length, no_arr, no_str)
    return yaml.dump(data, Dumper=_Dumper, allow_unicode=True, width=sys.maxsize, default_flow_style=flow_style)


def pick_field(msg, path):
    """`--field a.b.c`: the value at that path, or a clear error."""
    value = msg
    for part in path.split("."):
        if not _is_message(value) or part not in value.get_fields_and_field_types():
            raise ValueError(f"invalid field '{path}': no '{part}' in {type(value).__name__}")
        value = getattr(value, part)
    return value


def set_message_fields(msg, values):
    """Fills `msg` from a dict (parsed YAML), recursing into nested messages and sequences of
    messages; an unknown field or a value of the wrong type is a ValueError naming it."""
    if values is None:
        return msg
    if not isinstance(values, dict):
        raise ValueError(f"{type(msg).__name__}: expected a mapping of field names, got {values!r}")
    fields = msg.get_fields_and_field_types()
    for name, value in values.items():
        if name not in fields:
            raise ValueError(f"{type(msg).__name__} has no field '{name}' (fields: {', '.join(fields)})")
        current = getattr(msg, name)
        try:
            if _is_message(current):
                set_message_fields(current, value)
                continue
            slot_type = fields[name]
            element = element_type(slot_type)
            if element is None:
                value = _primitive(slot_type, value)
            elif not isinstance(value, list):
                raise ValueError(f"expected a list, got {value!r}")
            elif "/" in element:  # a sequence or array of messages
                cls = interfaces.interface_class(element)
                value = [set_message_fields(cls(), v) for v in value]
            else:
                value = [_primitive(element, v) for v in value]
            setattr(msg, name, value)
        except (TypeError, AssertionError, ValueError) as e:
            raise ValueError(f"field '{name}' ({fields[name]}): {e}") from None
    return msg


def element_type(slot_type):
    """The element type of a sequence or array field type (`sequence<T>`, `sequence<T, N>`,
    `T[N]`, as `get_fields_and_field_types` writes them), or None for a single value."""
    if slot_type.startswith("sequence<"):
        return slot_type[len("sequence<"):].rstrip(">").split(",")[0].strip()
    if slot_type.endswith("]"):
        return slot_type.split("[", 1)[0]
    return None


INTEGERS = {"octet", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"}


def _primitive(slot_type, value):
    """A YAML scalar checked against (and converted to) the field's primitive type."""
    base = slot_type.split("<", 1)[0]
    if base in ("string", "wstring"):
        if not isinstance(value, str):
            raise ValueError(f"expected a string, got {value!r}")
    elif base == "boolean":
        if not isinstance(value, bool):
            raise ValueError(f"expected true or false, got {value!r}")
    elif base in ("float", "double"):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"expected a number, got {value!r}")
        value = float(value)
    elif base in INTEGERS:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"expected an integer, got {value!r}")
    return value
