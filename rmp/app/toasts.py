"""One message per upload: when our check refuses an uploaded file, viser's own toast ("Uploading <name> ...",
then "File uploaded successfully.") is taken away and ours, in red with the reason, is shown instead.

viser has no public way to do this. Its browser client names the upload toast "upload-<transfer uuid>", and the
browser sends that uuid to the server when the upload starts (`FileTransferStartUpload`). This module listens for
the start message (remembering the last transfer per client and button) and, on a refusal, sends the client
viser's "remove notification" for that name (again after `HIDE_AGAIN_S`, in case the client redraws its toast a
little late: a removed toast stays removed), then shows ours through the public `add_notification`. It leans on
viser 1.1's internals (`viser._messages`, the server's and the client's websocket objects), so it is used only
with viser 1.1; with another version, or where those internals are missing, our toast is shown beside viser's.
"""

from __future__ import annotations

import threading

import viser
from viser import _messages  # viser's message classes: private, see the module docstring

HIDE_AGAIN_S = (0.4, 1.5)  # [s] the upload toast is removed again after these delays
CLOSE_S = 10.0  # [s] our toast closes by itself after this
VISER_SERIES = "1.1"  # the viser version whose client names its upload toast as this module expects


class UploadToasts:
    """Which upload each client's button sent last, and the refusal that replaces its toast."""

    def __init__(self, server) -> None:
        self._last: dict[tuple[int, str], str] = {}
        self._lock = threading.Lock()
        self.replacing = viser.__version__.startswith(VISER_SERIES + ".")
        if self.replacing:
            try:
                server._websock_server.register_handler(_messages.FileTransferStartUpload, self._started)
            except AttributeError:  # internals not as expected: refusals get their own toast
                self.replacing = False
        server.on_client_disconnect(self._gone)

    def _started(self, client_id, message) -> None:
        with self._lock:
            self._last[(int(client_id), str(message.source_component_uuid))] = str(message.transfer_uuid)

    def _gone(self, client) -> None:
        with self._lock:
            for key in [k for k in self._last if k[0] == int(client.client_id)]:
                del self._last[key]

    def transfer_of(self, client, button) -> str | None:
        """The uuid of the last upload `client` sent through `button` (a viser upload button), or None."""
        with self._lock:
            return self._last.get((int(client.client_id), str(button._impl.uuid)))

    def refuse(self, client, button, title: str, body: str) -> bool:
        """Show `title` and `body` in red to `client`, and take viser's toast of its last upload through `button`
        away; True if that toast was taken away, False if ours is shown beside it."""
        if client is None:
            return False
        removed = False
        try:
            transfer = self.transfer_of(client, button) if self.replacing else None
            if transfer is not None:
                msg = _messages.RemoveNotificationMessage("upload-" + transfer)
                conn = client._websock_connection
                conn.queue_message(msg)
                for delay in HIDE_AGAIN_S:
                    threading.Timer(delay, conn.queue_message, args=(msg,)).start()
                removed = True
        except (AttributeError, TypeError):
            removed = False
        client.add_notification(title, body, color="red", auto_close_seconds=CLOSE_S)
        return removed
