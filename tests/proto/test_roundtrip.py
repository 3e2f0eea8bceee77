"""Every message type in smallsize.proto encodes and decodes to itself.

Each message is filled twice: with only its required fields (the smallest valid message) and
with every field set (nested messages to a few levels, two items per repeated field, the first
member of each oneof), then serialized, parsed and compared, and also sent through the
JSON mapping `smallsize log dump` uses.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from google.protobuf import duration_pb2, json_format
from google.protobuf.descriptor import Descriptor, FieldDescriptor
from google.protobuf.message import Message
from google.protobuf.message_factory import GetMessageClass

import smallsize.proto

MAX_DEPTH = 3  # optional sub-messages below this are left unset (recursive types end)

_SCALARS: dict[int, list[Any]] = {
    FieldDescriptor.TYPE_DOUBLE: [1.5, -2.25],
    FieldDescriptor.TYPE_FLOAT: [0.5, -4.0],  # exact in float32
    FieldDescriptor.TYPE_INT32: [-7, 2**31 - 1],
    FieldDescriptor.TYPE_SINT32: [-7, 8],
    FieldDescriptor.TYPE_SFIXED32: [-7, 9],
    FieldDescriptor.TYPE_INT64: [-(2**40), 2**63 - 1],
    FieldDescriptor.TYPE_SINT64: [-(2**40), 3],
    FieldDescriptor.TYPE_SFIXED64: [-(2**40), 4],
    FieldDescriptor.TYPE_UINT32: [7, 2**32 - 1],
    FieldDescriptor.TYPE_FIXED32: [7, 1],
    FieldDescriptor.TYPE_UINT64: [2**40, 2**64 - 1],
    FieldDescriptor.TYPE_FIXED64: [2**40, 2],
    FieldDescriptor.TYPE_BOOL: [True, False],
    FieldDescriptor.TYPE_STRING: ["robot ü", ""],
    FieldDescriptor.TYPE_BYTES: [b"\x00\xff", b"x"],
}


def _all_descriptors() -> Iterator[Descriptor]:
    proto_dir = Path(smallsize.proto.__file__).parent
    for info in sorted(pkgutil.iter_modules([str(proto_dir)]), key=lambda m: m.name):
        if not info.name.endswith("_pb2"):
            continue
        module = importlib.import_module(f"smallsize.proto.{info.name}")
        stack = list(module.DESCRIPTOR.message_types_by_name.values())
        while stack:
            desc = stack.pop(0)
            if desc.GetOptions().map_entry:
                continue  # map entries are exercised through their map field
            yield desc
            stack.extend(desc.nested_types)


DESCRIPTORS = list(_all_descriptors())


def _values(field: FieldDescriptor) -> list[Any]:
    if field.type == FieldDescriptor.TYPE_ENUM:
        numbers = [v.number for v in field.enum_type.values]
        return [numbers[-1], numbers[0]]
    return _SCALARS[field.type]


def _fill(msg: Message, depth: int, everything: bool) -> None:
    seen_oneofs: set[str] = set()
    for field in msg.DESCRIPTOR.fields:
        if not (field.is_required or everything):
            continue
        oneof = field.containing_oneof
        if oneof is not None:
            if oneof.name in seen_oneofs:
                continue  # a second member would replace the first
            seen_oneofs.add(oneof.name)
        if field.message_type is not None:
            if not field.is_required and depth >= MAX_DEPTH:
                continue
            if field.message_type.full_name == "google.protobuf.Any":
                # an Any must hold a type the JSON mapping can look up
                items = getattr(msg, field.name)
                for item in [items.add()] if field.is_repeated else [items]:
                    item.Pack(duration_pb2.Duration(seconds=3, nanos=5))
            elif field.message_type.GetOptions().map_entry:
                _fill_map(getattr(msg, field.name), field, depth)
            elif field.is_repeated:
                for _ in range(2):
                    _fill(getattr(msg, field.name).add(), depth + 1, everything)
            else:
                sub = getattr(msg, field.name)
                sub.SetInParent()  # a message of only optional fields is still "set"
                _fill(sub, depth + 1, everything)
        elif field.is_repeated:
            getattr(msg, field.name).extend(_values(field))
        else:
            setattr(msg, field.name, _values(field)[0])


def _fill_map(container: Any, field: FieldDescriptor, depth: int) -> None:
    key_field = field.message_type.fields_by_name["key"]
    value_field = field.message_type.fields_by_name["value"]
    for key in _values(key_field):
        if value_field.message_type is not None:
            _fill(container[key], depth + 1, everything=True)
        else:
            container[key] = _values(value_field)[0]


def _round_trip(msg: Message) -> None:
    assert msg.IsInitialized(), msg.FindInitializationErrors()
    cls = type(msg)
    data = msg.SerializeToString()
    parsed = cls.FromString(data)
    assert parsed == msg
    assert parsed.SerializeToString(deterministic=True) == msg.SerializeToString(deterministic=True)
    as_dict = json_format.MessageToDict(msg, preserving_proto_field_name=True)
    assert json_format.ParseDict(as_dict, cls()) == msg


def test_every_module_contributes_messages() -> None:
    files = {d.file.name for d in DESCRIPTORS}
    proto_dir = Path(smallsize.proto.__file__).parent
    # a .proto that only defines enums would have no message: all of ours have some
    assert len(files) == len(list(proto_dir.glob("*.proto")))
    names = {d.full_name for d in DESCRIPTORS}
    assert {"SSL_WrapperPacket", "TrackerWrapperPacket"} <= names
    assert any(n.endswith("Referee") for n in names)


@pytest.mark.parametrize("desc", DESCRIPTORS, ids=lambda d: d.full_name)
def test_message_round_trips(desc: Descriptor) -> None:
    cls = GetMessageClass(desc)
    minimal = cls()
    _fill(minimal, 0, everything=False)
    _round_trip(minimal)
    full = cls()
    _fill(full, 0, everything=True)
    _round_trip(full)
    if any(not f.is_required for f in desc.fields):
        assert full.ByteSize() > minimal.ByteSize()  # the optional fields did go on the wire
