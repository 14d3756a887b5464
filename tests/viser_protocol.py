"""A minimal viser websocket client for wiring tests: it speaks viser's protocol the way the browser does.

Every private viser name the tests depend on (``viser._messages``, the wire format) lives in this
one module, so a viser upgrade that moves them breaks one file.

Wire format (viser 1.1, ``viser/infra/_infra.py`` ``_message_producer`` and the client's
``WebsocketClientWorker.ts`` ``decodeHybridMessage``):

* server -> client, one websocket frame per window of messages::

      [8 bytes] decompressed msgpack size (little-endian uint64)
      [8 bytes] compressed msgpack size (little-endian uint64)
      [N bytes] zstd-compressed msgpack {"messages": [...], "timestampSec": ..., "binaryBufferLengths": [...]}
      then each binary buffer, each starting at an 8-byte aligned offset of the frame

  Each message is a dict with ``"type"`` (the message class name) and its fields; numpy arrays
  are replaced by placeholders ``{"__binary_index": i, "dtype": "<f4"}``.
* client -> server: one frame per message, plain msgpack of ``Message.as_serializable_dict()``;
  the websocket subprotocol is ``viser-v<version>``. The server counts a client as connected
  (runs ``on_client_connect``, resolves its GUI events) only after a first ``ViewerCameraMessage``.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import msgspec.msgpack
import numpy as np
import viser
import websockets.exceptions
import websockets.sync.client
import zstandard
from typing_extensions import Self
from viser import _messages

__all__ = ["ViserClient", "yaw_wxyz"]


def yaw_wxyz(theta: float) -> tuple[float, float, float, float]:
    """A rotation about +z by ``theta`` as a (w, x, y, z) quaternion."""
    return (math.cos(theta / 2), 0.0, 0.0, math.sin(theta / 2))


_GUI_CREATE_TAG = "GuiComponentMessage"
_SCENE_CREATE_TAG = "SceneNodeMessage"


def _names_with_tag(tag: str) -> frozenset[str]:
    return frozenset(c.__name__ for c in _messages.Message.get_subclasses() if tag in getattr(c, "_tags", ()))


class ViserClient:
    """One websocket client of a viser server, holding the GUI and scene state it was sent.

    ``gui`` maps a GUI element's uuid to ``{"type", "value", "props", "container_uuid"}`` with
    updates applied; ``scene`` maps a scene node's name to ``{"type", "props", "position",
    "wxyz", "visible"}``; ``history`` maps a uuid to every ``_markdown`` content it was sent, in order.
    Read them inside ``with client.lock`` or through the methods, which do.
    """

    def __init__(self, port: int, host: str = "127.0.0.1", *, connect_timeout: float = 10.0) -> None:
        self.url = f"ws://{host}:{port}"
        self.lock = threading.RLock()
        self._changed = threading.Condition(self.lock)
        self.gui: dict[str, dict[str, Any]] = {}
        self.scene: dict[str, dict[str, Any]] = {}
        self.history: dict[str, list[str]] = {}
        self.received: list[str] = []     # type names of every message received, in order
        self.notifications: list[dict[str, Any]] = []
        self.downloads: list[dict[str, Any]] = []   # FileTransferStartDownload messages, in order
        self.error: BaseException | None = None
        self.replayed = threading.Event()  # the server's replay of its persistent state is complete
        self._closed = threading.Event()
        self._gui_types = _names_with_tag(_GUI_CREATE_TAG)
        self._scene_types = _names_with_tag(_SCENE_CREATE_TAG)
        self._zstd = zstandard.ZstdDecompressor()
        self._ws = websockets.sync.client.connect(
            self.url, subprotocols=[f"viser-v{viser.__version__}"], max_size=None, compression=None,
            open_timeout=connect_timeout)
        self._thread = threading.Thread(target=self._receive_loop, daemon=True, name="viser-test-client")
        self._thread.start()
        self.send(_messages.ViewerCameraMessage(
            wxyz=(1.0, 0.0, 0.0, 0.0), position=(1.7, -1.3, 1.74), fov=1.0, near=0.01, far=100.0,
            image_height=600, image_width=960, look_at=(0.4, 0.0, 0.74), up_direction=(0.0, 0.0, 1.0)))
        if not self.replayed.wait(connect_timeout):
            self.close()
            raise TimeoutError(f"{self.url}: the server did not finish sending its state in {connect_timeout} s")

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        self._closed.set()
        self._ws.close()
        self._thread.join(timeout=5)

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ receiving
    def _receive_loop(self) -> None:
        try:
            while not self._closed.is_set():
                try:
                    frame = self._ws.recv()
                except websockets.exceptions.ConnectionClosed:
                    return
                if isinstance(frame, str):
                    raise TypeError(f"unexpected text frame from the viser server: {frame[:80]!r}")
                messages = self._decode(frame)
                with self.lock:
                    for m in messages:
                        self._apply(m)
                    self._changed.notify_all()
        except BaseException as exc:  # noqa: BLE001 - reported through wait_for
            self.error = exc
        finally:
            with self.lock:
                self._changed.notify_all()

    def _decode(self, frame: bytes) -> list[dict[str, Any]]:
        size = int.from_bytes(frame[0:8], "little")
        compressed = int.from_bytes(frame[8:16], "little")
        payload = msgspec.msgpack.decode(self._zstd.decompress(frame[16:16 + compressed], max_output_size=size))
        buffers = []
        offset = 16 + compressed
        for length in payload.get("binaryBufferLengths") or ():
            offset += (8 - offset % 8) % 8
            buffers.append(memoryview(frame)[offset:offset + length])
            offset += length

        def restore(value: Any) -> Any:
            if isinstance(value, dict):
                if "__binary_index" in value and "dtype" in value:
                    return np.frombuffer(buffers[value["__binary_index"]], dtype=np.dtype(value["dtype"]))
                return {k: restore(v) for k, v in value.items()}
            if isinstance(value, list):
                return [restore(v) for v in value]
            return value

        return [restore(m) for m in payload["messages"]] if buffers else list(payload["messages"])

    def _apply(self, m: dict[str, Any]) -> None:
        kind = m["type"]
        self.received.append(kind)
        if kind in self._gui_types:
            self.gui[m["uuid"]] = {"type": kind, "value": m.get("value"), "props": dict(m.get("props") or {}),
                                   "container_uuid": m.get("container_uuid")}
            self._remember(m["uuid"])
        elif kind == _messages.GuiUpdateMessage.__name__:
            element = self.gui.setdefault(m["uuid"], {"type": None, "value": None, "props": {}, "container_uuid": None})
            for key, value in m["updates"].items():
                if key == "value":
                    element["value"] = value
                else:
                    element["props"][key] = value
            self._remember(m["uuid"])
        elif kind == _messages.GuiRemoveMessage.__name__:
            self.gui.pop(m["uuid"], None)
        elif kind in self._scene_types:
            self.scene[m["name"]] = {"type": kind, "props": dict(m.get("props") or {}), "position": None,
                                     "wxyz": None, "visible": True}
        elif kind == _messages.SceneNodeUpdateMessage.__name__:
            self.scene.setdefault(m["name"], {"type": None, "props": {}, "position": None, "wxyz": None,
                                              "visible": True})["props"].update(m["updates"])
        elif kind == _messages.SetPositionMessage.__name__:
            if m["name"] in self.scene:
                self.scene[m["name"]]["position"] = tuple(m["position"])
        elif kind == _messages.SetOrientationMessage.__name__:
            if m["name"] in self.scene:
                self.scene[m["name"]]["wxyz"] = tuple(m["wxyz"])
        elif kind == _messages.SetSceneNodeVisibilityMessage.__name__:
            if m["name"] in self.scene:
                self.scene[m["name"]]["visible"] = bool(m["visible"])
        elif kind == _messages.RemoveSceneNodeMessage.__name__:
            self.scene.pop(m["name"], None)
        elif kind in (_messages.NotificationShowMessage.__name__, _messages.NotificationUpdateMessage.__name__):
            self.notifications.append({"uuid": m["uuid"], **dict(m.get("props") or {})})
        elif kind == "FileTransferStartDownload":
            self.downloads.append({"filename": m.get("filename"), "save_immediately": m.get("save_immediately"),
                                   "size_bytes": m.get("size_bytes")})
        elif kind == _messages.ReplayDoneMessage.__name__:
            self.replayed.set()

    def _remember(self, uuid: str) -> None:
        content = self.gui[uuid]["props"].get("_markdown")
        if content is not None:
            seen = self.history.setdefault(uuid, [])
            if not seen or seen[-1] != content:
                seen.append(content)

    # ------------------------------------------------------------------ reading the state
    def uuid(self, label: str, kind: str | None = None) -> str:
        """The uuid of the one GUI element labelled ``label`` (optionally of message type ``kind``)."""
        with self.lock:
            found = [u for u, e in self.gui.items() if e["props"].get("label") == label
                     and (kind is None or e["type"] == kind)]
            if len(found) != 1:
                labels = sorted({str(e["props"].get("label")) for e in self.gui.values() if e["props"].get("label")})
                raise LookupError(f"{len(found)} GUI elements labelled {label!r}"
                                  f"{f' of type {kind}' if kind else ''} (labels: {labels})")
            return found[0]

    def element(self, uuid: str) -> dict[str, Any]:
        with self.lock:
            e = self.gui[uuid]
            return {**e, "props": dict(e["props"])}

    def value(self, label: str) -> Any:
        return self.element(self.uuid(label))["value"]

    def markdown_uuid(self, predicate: Callable[[str], bool]) -> str:
        """The uuid of the one markdown element whose current content satisfies ``predicate``."""
        with self.lock:
            found = [u for u, e in self.gui.items() if e["type"] == _messages.GuiMarkdownMessage.__name__
                     and predicate(str(e["props"].get("_markdown", "")))]
            if len(found) != 1:
                contents = [e["props"].get("_markdown") for e in self.gui.values()
                            if e["type"] == _messages.GuiMarkdownMessage.__name__]
                raise LookupError(f"{len(found)} markdown elements match (contents: {contents})")
            return found[0]

    def markdown(self, uuid: str) -> str:
        """The latest content of a markdown element."""
        with self.lock:
            return str(self.gui[uuid]["props"].get("_markdown", ""))

    def markdown_history(self, uuid: str) -> list[str]:
        """Every content a markdown element was sent, oldest first (the server may coalesce quick updates)."""
        with self.lock:
            return list(self.history.get(uuid, []))

    def node(self, name: str) -> dict[str, Any] | None:
        """A copy of a scene node's state, or None."""
        with self.lock:
            n = self.scene.get(name)
            return None if n is None else {**n, "props": dict(n["props"])}

    def wait_for(self, predicate: Callable[[], Any], timeout: float, what: str = "the condition") -> Any:
        """Wait until ``predicate()`` is truthy (checked on every message and every 50 ms); return its value.

        The predicate may look at this client's state and at anything else (the server's objects).
        Raises AssertionError naming ``what`` on timeout or if the connection failed.
        """
        deadline = time.monotonic() + timeout
        with self.lock:
            while True:
                result = predicate()
                if result:
                    return result
                if self.error is not None:
                    raise AssertionError(f"waiting for {what}: the client failed: {self.error!r}") from self.error
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"timed out after {timeout} s waiting for {what}")
                self._changed.wait(min(left, 0.05))

    # ------------------------------------------------------------------ acting
    def send(self, message: _messages.Message) -> None:
        self._ws.send(msgspec.msgpack.encode(message.as_serializable_dict()))

    def click(self, label: str) -> None:
        """Press the button labelled ``label`` (as the browser does, even if it shows disabled)."""
        uuid = self.uuid(label, _messages.GuiButtonMessage.__name__)
        self.send(_messages.GuiUpdateMessage(uuid, {"value": True}))

    def set_value(self, label: str, value: Any) -> None:
        """Set the value of the input labelled ``label`` (slider, number, checkbox, text, dropdown…)."""
        uuid = self.uuid(label)
        self.send(_messages.GuiUpdateMessage(uuid, {"value": value}))
        with self.lock:  # the server echoes an update to every client but the one that sent it
            self.gui[uuid]["value"] = value

    def drag(self, name: str, position: tuple[float, float, float], wxyz: tuple[float, float, float, float],
             *, owner: str = "") -> None:
        """Drag the transform-controls gizmo ``name`` to a pose: drag start, one update, drag end."""
        self.drag_path(name, [(position, wxyz)], owner=owner)

    def drag_path(self, name: str, poses: Sequence[tuple[Sequence[float], Sequence[float]]], *, owner: str = "") -> None:
        """Drag the gizmo ``name`` through ``poses`` ((position, wxyz) each): drag start, an update per pose, drag end.

        Sent back to back, with no wait: as fast as a browser could send them.
        """
        self.send(_messages.TransformControlsDragStartMessage(name=name, owner=owner))
        for position, wxyz in poses:
            self.send(_messages.TransformControlsUpdateMessage(name=name, wxyz=tuple(float(v) for v in wxyz),
                                                               position=tuple(float(v) for v in position), owner=owner))
        self.send(_messages.TransformControlsDragEndMessage(name=name, owner=owner))
