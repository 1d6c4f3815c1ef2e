"""The browser test's recording proxy on its own (no browser): a request is noted by its
first line and refused; a connection that closes before its first byte is counted as
unused, not as a request (Chromium opens such spare connections to its proxy)."""

import socket
import time

from _studio_browser import Outbound


def _wait(predicate, timeout: float = 5.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < end, "the proxy did not record the connection"
        time.sleep(0.01)


def test_a_request_is_seen_and_an_empty_connection_is_not():
    proxy = Outbound()
    try:
        socket.create_connection(("127.0.0.1", proxy.port)).close()
        _wait(lambda: proxy.unused == 1)
        assert proxy.seen == []
        with socket.create_connection(("127.0.0.1", proxy.port)) as conn:
            conn.sendall(b"GET http://example.org/x HTTP/1.1\r\nHost: example.org\r\n\r\n")
            assert conn.recv(4096).startswith(b"HTTP/1.1 403")
        _wait(lambda: len(proxy.seen) == 1)
        assert proxy.of_the_page() == ["GET http://example.org/x HTTP/1.1"]
        assert proxy.unused == 1
    finally:
        proxy.close()
