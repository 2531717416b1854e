"""One message per upload: when our check refuses an uploaded file, viser's own toast ("Uploading <name> ...",
then "File uploaded successfully.") becomes ours, in red, with the reason.

viser has no public way to do this. Its browser client names the upload toast "upload-<transfer uuid>" and the
browser sends that uuid to the server when the upload starts (`FileTransferStartUpload`); a notification update
sent under that name replaces the toast's title, text and colour. This module listens for the start message
(remembering the last transfer per client and button) and sends the update. It leans on viser 1.1's internals
(`viser._messages`, the server's and client's websocket objects); where they are not as expected it falls
back to a separate red notification beside viser's toast, which is what older versions of the app did.
"""

from __future__ import annotations

import threading

from viser import _messages  # viser's message classes: private, see the module docstring

RESEND_S = 0.4  # [s] the update is sent again after this: the client may redraw its own toast a frame late
CLOSE_S = 10.0  # [s] our toast closes by itself after this


class UploadToasts:
    """Which upload each client's button sent last, and the refusal that replaces its toast."""

    def __init__(self, server) -> None:
        self._last: dict[tuple[int, str], str] = {}
        self._lock = threading.Lock()
        try:
            server._websock_server.register_handler(_messages.FileTransferStartUpload, self._started)
            self.replacing = True
        except AttributeError:  # another viser: refusals get their own toast
            self.replacing = False

    def _started(self, client_id, message) -> None:
        with self._lock:
            self._last[(int(client_id), str(message.source_component_uuid))] = str(message.transfer_uuid)

    def transfer_of(self, client, button) -> str | None:
        """The uuid of the last upload `client` sent through `button` (a viser upload button), or None."""
        with self._lock:
            return self._last.get((int(client.client_id), str(button._impl.uuid)))

    def refuse(self, client, button, title: str, body: str) -> bool:
        """Show `title` and `body` in red in place of viser's toast for `client`'s last upload through `button`;
        True if the toast was replaced, False if a separate notification was shown instead."""
        if client is None:
            return False
        try:
            transfer = self.transfer_of(client, button) if self.replacing else None
            if transfer is not None:
                props = _messages.NotificationProps(title=title, body=body, loading=False, with_close_button=True,
                                            auto_close_seconds=CLOSE_S, color="red")
                msg = _messages.NotificationUpdateMessage("upload-" + transfer, props)
                conn = client._websock_connection
                conn.queue_message(msg)
                threading.Timer(RESEND_S, conn.queue_message, args=(msg,)).start()
                return True
        except (AttributeError, TypeError):
            pass
        client.add_notification(title, body, color="red", auto_close_seconds=CLOSE_S)
        return False
