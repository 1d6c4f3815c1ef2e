"""The worker's messages: JSON objects, each sent as its length (4 bytes, big-endian) and
its UTF-8 text.  JSON, not pickle: a message is data, never code."""

import json
import socket
import struct

#: the largest message either side accepts, bytes
LARGEST = 1 << 24


class Closed(ConnectionError):
    """The other side closed the connection."""


def send(sock: socket.socket, message: dict) -> None:
    data = json.dumps(message).encode()
    sock.sendall(struct.pack(">I", len(data)) + data)


def _exactly(sock: socket.socket, n: int) -> bytes:
    chunks, left = [], n
    while left:
        chunk = sock.recv(min(left, 1 << 16))
        if not chunk:
            raise Closed("the connection was closed")
        chunks.append(chunk)
        left -= len(chunk)
    return b"".join(chunks)


def receive(sock: socket.socket) -> dict:
    (n,) = struct.unpack(">I", _exactly(sock, 4))
    if n > LARGEST:
        raise ValueError(f"a message of {n} bytes is over the limit")
    message = json.loads(_exactly(sock, n))
    if not isinstance(message, dict):
        raise ValueError("a message is a JSON object")
    return message
