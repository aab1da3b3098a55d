"""A reading Foxglove WebSocket client for the live benchmark: subscribes to the named topics
(all advertised ones with none named), reads every frame until SIGINT / SIGTERM, then prints
how many message frames it got as JSON.

Usage: python bench/live_client.py ws://HOST:PORT [TOPIC ...]
"""

from __future__ import annotations

import asyncio
import json
import signal
import sys

import websockets

SUBPROTOCOLS = ["foxglove.sdk.v1", "foxglove.websocket.v1"]


async def run(url: str, topics: list[str]) -> int:
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    frames = 0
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
        while not stop.is_set():
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.2)
            except TimeoutError:
                continue
            frames += isinstance(frame, bytes) and frame[:1] == b"\x01"
    print(json.dumps({"frames": frames}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(asyncio.run(run(sys.argv[1], sys.argv[2:])))
