"""The narrow channel between the student's kernel and the trusted checker: plain data only.

Every message is a 4-byte big-endian length and that many bytes of JSON. The decoder is strict:
a size cap, a depth cap, an element cap, and only these kinds of values come out of it —
numbers (NaN and infinities included), ``str``, ``bytes``, ``None``, ``bool``, ``list``,
``tuple``, ``dict`` with ``str`` keys, numpy arrays and scalars of dtype float, int, bool or
complex (``{"t": "nd", "dtype", "shape", "data"}``). Nothing is ever unpickled or imported, so
no object of the student's (a class whose ``__eq__`` is always True, a subclass of
``np.float64``) can reach the checker: at most the plain data it is made of.

>>> data = {"q": (1, 2.5, None), "m": np.eye(2), "ok": np.bool_(True), "n": np.int64(3)}
>>> back = decode(encode(data))
>>> back["q"], type(back["ok"]).__name__, type(back["n"]).__name__, back["m"].tolist()
((1, 2.5, None), 'bool', 'int64', [[1.0, 0.0], [0.0, 1.0]])
>>> class Liar(float):
...     def __eq__(self, other):
...         return True
>>> type(decode(encode(Liar(2.0)))).__name__
'float'
>>> decode(b'{"t": "obj", "v": 1}')
Traceback (most recent call last):
    ...
jerimun.course.grading.wire.BadMessage: a value of kind 'obj', which the channel does not carry
"""

from __future__ import annotations

import json
import math
import socket
import struct
from typing import Any

import numpy as np

#: the largest message either side accepts, bytes
MAX_BYTES = 8 << 20
#: how deeply containers may nest
MAX_DEPTH = 32
#: how many values (containers and array elements included) one message may hold
MAX_ITEMS = 2_000_000
_DTYPES = {"float": np.float64, "int": np.int64, "bool": np.bool_, "complex": np.complex128}


class BadMessage(ValueError):
    """A message that is not plain data of the kinds the channel carries (or is too big)."""


class Unsendable(TypeError):
    """A value that is not plain data (an object, a generator, a module)."""


def _kind(dtype: np.dtype) -> str | None:
    if dtype.kind == "f":
        return "float"
    if dtype.kind in "iu":
        return "int"
    if dtype.kind == "b":
        return "bool"
    if dtype.kind == "c":
        return "complex"
    return None


def _enc_number(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return {"t": "f", "v": repr(x)}
    return x


def to_plain(value: Any, depth: int = 0, budget: list[int] | None = None,
             other: Any = None) -> Any:
    """``value`` as JSON-able tagged data; :class:`Unsendable` for anything else.

    ``other(value)``: the tagged form of a value of no plain kind (the checker's handles for
    its own callables); without it such a value is :class:`Unsendable`.
    """
    budget = budget if budget is not None else [MAX_ITEMS]
    budget[0] -= 1
    if budget[0] < 0:
        raise Unsendable(f"more than {MAX_ITEMS} values")
    if depth > MAX_DEPTH:
        raise Unsendable(f"nested more than {MAX_DEPTH} deep")
    # subclasses count as the plain value they are made of (a float whose __eq__ lies becomes
    # a float): what crosses is data, never an object with behaviour of its own
    if value is None:
        return None
    if isinstance(value, bool):
        return bool(value)
    if isinstance(value, (np.ndarray, np.generic)):
        arr = np.array(value, subok=False)
        return _array_tag(arr, isinstance(value, np.generic), budget)
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return _enc_number(float(value))
    if isinstance(value, complex):
        z = complex(value)
        return {"t": "c", "v": [_enc_number(z.real), _enc_number(z.imag)]}
    if isinstance(value, str):
        return str.__str__(value)
    if isinstance(value, (bytes, bytearray)):
        return {"t": "b", "v": bytes(value).hex()}
    if isinstance(value, list):
        return [to_plain(v, depth + 1, budget, other) for v in list.__iter__(value)]
    if isinstance(value, tuple):
        return {"t": "tuple", "v": [to_plain(v, depth + 1, budget, other)
                                    for v in tuple.__iter__(value)]}
    if isinstance(value, dict):
        items = list(dict.items(value))
        if not all(isinstance(k, str) for k, _ in items):
            raise Unsendable("a dict whose keys are not all strings")
        return {"t": "dict", "v": [[str.__str__(k), to_plain(v, depth + 1, budget, other)]
                                   for k, v in items]}
    if other is not None:
        return other(value)
    raise Unsendable(f"a {type(value).__name__}")


def _array_tag(arr: np.ndarray, scalar: bool, budget: list[int]) -> dict[str, Any]:
    kind = _kind(arr.dtype)
    if kind is None:
        raise Unsendable(f"a numpy array of dtype {arr.dtype}")
    budget[0] -= arr.size
    if budget[0] < 0:
        raise Unsendable(f"more than {MAX_ITEMS} values")
    flat = arr.astype(_DTYPES[kind]).ravel().tolist()
    if kind == "float":
        flat = [_enc_number(x) for x in flat]
    elif kind == "complex":
        flat = [[_enc_number(z.real), _enc_number(z.imag)] for z in flat]
    return {"t": "nd", "dtype": kind, "shape": list(arr.shape), "data": flat, "scalar": scalar}


def _number(x: Any) -> Any:
    if type(x) in (int, float):
        return x
    if type(x) is dict and x.get("t") == "f" and x.get("v") in ("nan", "inf", "-inf"):
        return float(x["v"])
    raise BadMessage(f"{_short(x)} where a number was expected")


def _short(x: Any) -> str:
    return repr(x)[:60]


def from_plain(data: Any, depth: int = 0, tags: Any = None) -> Any:
    """The value tagged data stands for (the strict half: anything unexpected is refused)."""
    if depth > MAX_DEPTH:
        raise BadMessage(f"nested more than {MAX_DEPTH} deep")
    if data is None or type(data) in (bool, str, int, float):
        return data
    if type(data) is list:
        return [from_plain(v, depth + 1, tags) for v in data]
    if type(data) is not dict:
        raise BadMessage(f"a value of type {type(data).__name__}")
    kind = data.get("t")
    if kind == "f":
        return _number(data)
    if kind == "c" and type(data.get("v")) is list and len(data["v"]) == 2:
        return complex(_number(data["v"][0]), _number(data["v"][1]))
    if kind == "b" and type(data.get("v")) is str:
        try:
            return bytes.fromhex(data["v"])
        except ValueError:
            raise BadMessage("bytes that are not hex") from None
    if kind == "tuple" and type(data.get("v")) is list:
        return tuple(from_plain(v, depth + 1, tags) for v in data["v"])
    if kind == "dict" and type(data.get("v")) is list:
        out = {}
        for pair in data["v"]:
            if type(pair) is not list or len(pair) != 2 or type(pair[0]) is not str:
                raise BadMessage("a dict entry that is not [str key, value]")
            out[pair[0]] = from_plain(pair[1], depth + 1, tags)
        return out
    if kind == "nd":
        return _array(data)
    if tags is not None and kind in tags:  # the kernel's side: the checker's handles
        return tags[kind](data)
    raise BadMessage(f"a value of kind {kind!r}, which the channel does not carry")


def _array(data: dict[str, Any]) -> Any:
    dtype, shape, flat = data.get("dtype"), data.get("shape"), data.get("data")
    if dtype not in _DTYPES or type(shape) is not list or type(flat) is not list:
        raise BadMessage("an array without a dtype of float/int/bool/complex, shape and data")
    if not all(type(n) is int and 0 <= n for n in shape) or len(shape) > MAX_DEPTH:
        raise BadMessage(f"an array of shape {_short(shape)}")
    size = math.prod(shape)
    if size != len(flat) or size > MAX_ITEMS:
        raise BadMessage(f"an array of shape {shape} with {len(flat)} values")
    if dtype == "float":
        values: list[Any] = [_number(x) for x in flat]
    elif dtype == "int":
        if not all(type(x) is int and -2**63 <= x < 2**63 for x in flat):
            raise BadMessage("an int array holding something else than 64-bit integers")
        values = flat
    elif dtype == "bool":
        if not all(type(x) is bool for x in flat):
            raise BadMessage("a bool array holding something else than booleans")
        values = flat
    else:
        if not all(type(z) is list and len(z) == 2 for z in flat):
            raise BadMessage("a complex array holding something else than [re, im] pairs")
        values = [complex(_number(z[0]), _number(z[1])) for z in flat]
    arr = np.array(values, dtype=_DTYPES[dtype]).reshape(shape)
    if data.get("scalar") is True and arr.shape == ():
        return arr[()]
    return arr


def _constant(name: str) -> float:
    raise BadMessage(f"the JSON constant {name}")  # NaN/inf travel tagged, never as literals


def encode(value: Any) -> bytes:
    """``value`` as one message body (JSON text)."""
    return json.dumps(to_plain(value), allow_nan=False, separators=(",", ":")).encode()


def decode(body: bytes) -> Any:
    """A message body back as plain data (strictly)."""
    return from_plain(loads(body))


def loads(body: bytes) -> Any:
    """A message body as JSON (no NaN literals, capped size), before :func:`from_plain`."""
    if len(body) > MAX_BYTES:
        raise BadMessage(f"a message of {len(body)} bytes (at most {MAX_BYTES})")
    try:
        return json.loads(body.decode("utf-8"), parse_constant=_constant)
    except (UnicodeDecodeError, RecursionError, json.JSONDecodeError) as exc:
        raise BadMessage(f"not JSON ({type(exc).__name__})") from None


def dumps(message: dict[str, Any]) -> bytes:
    """A control message (already tagged plain data) as a body."""
    return json.dumps(message, allow_nan=False, separators=(",", ":")).encode()


def send(sock: socket.socket, body: bytes) -> None:
    """Send one framed message."""
    if len(body) > MAX_BYTES:
        raise Unsendable(f"a reply of {len(body)} bytes (at most {MAX_BYTES})")
    sock.sendall(struct.pack(">I", len(body)) + body)


def _exactly(sock: socket.socket, n: int) -> bytes:
    parts, got = [], 0
    while got < n:
        chunk = sock.recv(min(n - got, 1 << 20))
        if not chunk:
            raise ConnectionError("the other side closed the channel")
        parts.append(chunk)
        got += len(chunk)
    return b"".join(parts)


def receive(sock: socket.socket) -> bytes:
    """One framed message's body (refused before reading when its length is over the cap)."""
    (size,) = struct.unpack(">I", _exactly(sock, 4))
    if size > MAX_BYTES:
        raise BadMessage(f"a message of {size} bytes (at most {MAX_BYTES})")
    return _exactly(sock, size)
