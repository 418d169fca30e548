"""`ui --foxglove`: a Foxglove WebSocket client (websockets, speaking the Foxglove protocol's
advertise/subscribe) receives /scan live from the UI, bound to 127.0.0.1."""

from __future__ import annotations

import asyncio
import json
import struct

import pytest
import websockets
from mcap_protobuf.decoder import DecoderFactory

from app.session.commands import Start
from app.session.process import EngineProcess
from app.ui.app import UiApp

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01      # server -> client binary opcode


@pytest.fixture(scope="module")
def app():
    ui = UiApp(EngineProcess(), port=0, foxglove_port=0)
    ui.send(Start())
    yield ui
    ui.close()


async def receive_scans(port: int, count: int, timeout: float = 30.0) -> tuple[dict, list]:
    async with websockets.connect(f"ws://127.0.0.1:{port}", subprotocols=SUBPROTOCOLS,
                                  close_timeout=1) as ws:
        scans: list[tuple[int, bytes]] = []
        channel = None
        async with asyncio.timeout(timeout):
            while len(scans) < count:
                msg = await ws.recv()
                if isinstance(msg, str):
                    op = json.loads(msg)
                    if op["op"] == "advertise" and channel is None:
                        channel = next((c for c in op["channels"] if c["topic"] == "/scan"),
                                       None)
                        if channel is not None:
                            await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                                {"id": 1, "channelId": channel["id"]}]}))
                elif msg[0] == MESSAGE_DATA:
                    sub, log_time = struct.unpack_from("<IQ", msg, 1)
                    assert sub == 1
                    scans.append((log_time, bytes(msg[13:])))
        return channel, scans


def decode_scan(channel: dict, data: bytes):
    import base64
    from types import SimpleNamespace

    schema = SimpleNamespace(id=1, name=channel["schemaName"], encoding="protobuf",
                             data=base64.b64decode(channel["schema"]))
    return DecoderFactory().decoder_for("protobuf", schema)(data)


def test_scan_arrives_live_over_the_foxglove_protocol(app):
    assert app.foxglove is not None and app.foxglove.port > 0
    channel, scans = asyncio.run(receive_scans(app.foxglove.port, count=3))
    assert channel["schemaName"] == "foxglove.LaserScan" and channel["encoding"] == "protobuf"
    times = [t for t, _ in scans]
    assert times == sorted(times) and len(set(times)) == 3     # three different scans
    scan = decode_scan(channel, scans[-1][1])
    assert scan.frame_id == "laser" and len(scan.ranges) == 360
    assert any(r < 3.5 for r in scan.ranges)                    # the world's walls are seen


def test_other_topics_are_advertised(app):
    async def advertised() -> set[str]:
        async with websockets.connect(f"ws://127.0.0.1:{app.foxglove.port}",
                                      subprotocols=SUBPROTOCOLS, close_timeout=1) as ws:
            topics: set[str] = set()
            async with asyncio.timeout(20):
                while len(topics) < 10:
                    msg = await ws.recv()
                    if isinstance(msg, str) and json.loads(msg)["op"] == "advertise":
                        topics |= {c["topic"] for c in json.loads(msg)["channels"]}
            return topics
    assert {"/scan", "/robot/pose", "/device/pose", "/tf", "/device/safety"} <= asyncio.run(
        advertised())
