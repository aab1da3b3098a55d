"""A reading Foxglove WebSocket client for the live benchmark: subscribes to the named topics
(all advertised ones with none named), receives every frame until SIGINT / SIGTERM or the
server closes, then prints the Message Data frames it got per topic as JSON.

It counts each frame by its subscription id but does not decode the CDR payload: decoding
is a viewer's cost on the viewer's machine (Foxglove runs on the user's computer), not
this one's. Receiving every frame here still costs this machine what a local client would.

Usage: python bench/live_client.py ws://HOST:PORT [TOPIC ...]
"""

from __future__ import annotations

import asyncio
import json
import signal
import struct
import sys

import websockets

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]
MESSAGE_DATA = 0x01  # opcode of a binary Message Data frame (ws-protocol spec)


async def receive(ws, counts: dict[int, int]) -> None:
    """Count every Message Data frame per subscription id until the connection closes."""
    try:
        async for frame in ws:
            if isinstance(frame, bytes) and frame[0] == MESSAGE_DATA:
                sub = struct.unpack_from("<I", frame, 1)[0]
                counts[sub] = counts.get(sub, 0) + 1
    except websockets.ConnectionClosed:
        pass


async def run(url: str, topics: list[str]) -> int:
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    counts: dict[int, int] = {}
    async with websockets.connect(url, subprotocols=SUBPROTOCOLS, max_size=None,
                                  ping_interval=None) as ws:
        channels: dict[str, int] = {}
        while not channels or (topics and not set(topics) <= set(channels)):
            msg = json.loads(await ws.recv())
            if msg.get("op") == "advertise":
                channels.update({c["topic"]: c["id"] for c in msg["channels"]})
        wanted = topics or sorted(channels)
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]} for i, t in enumerate(wanted)]}))
        print(f"live_client: subscribed to {len(wanted)} topics", flush=True)
        reader = asyncio.create_task(receive(ws, counts))
        await asyncio.wait([reader, asyncio.create_task(stop.wait())],
                           return_when=asyncio.FIRST_COMPLETED)
        reader.cancel()
    print(json.dumps({"frames": {wanted[i]: n for i, n in sorted(counts.items())}}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(asyncio.run(run(sys.argv[1], sys.argv[2:])))
