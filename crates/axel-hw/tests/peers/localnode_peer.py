"""A third-party CANopen device for axel-hw's tests: python-canopen's LocalNode on
python-can's slcan interface over a TCP socket (``socket://HOST:PORT``, pyserial's URL
handler), answering SDO, following NMT, producing heartbeats when 0x1017 is written, and
copying what RPDO1 brings (0x2000) into 0x2001 so the master can read it back.

Usage: localnode_peer.py PORT NODE_ID
"""

import sys
import time
from pathlib import Path

import canopen


def main() -> None:
    port, node_id = int(sys.argv[1]), int(sys.argv[2], 0)
    network = canopen.Network()
    network.connect(
        interface="slcan",
        channel=f"socket://127.0.0.1:{port}",
        bitrate=1_000_000,
        sleep_after_open=0,
    )
    od = canopen.import_od(str(Path(__file__).with_name("axel_peer.eds")), node_id)
    node = canopen.LocalNode(node_id, od)
    network.add_node(node)
    # Boot as a CiA 301 device does: boot-up message, then pre-operational.
    node.nmt.send_command(0x82)
    node.nmt.send_command(0x80)

    def on_rpdo(pdo_map) -> None:
        value = pdo_map["Target value"].raw
        node.set_data(0x2001, 0, value.to_bytes(4, "little"), check_writable=False)

    print("ready", flush=True)
    subscribed = False
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if not subscribed and node.nmt.state == "OPERATIONAL":
            # The master configured RPDO1 by SDO in pre-operational: take it over now.
            node.rpdo.read(from_od=False)
            node.rpdo[1].add_callback(on_rpdo)
            node.rpdo.subscribe()
            node.set_data(0x2002, 0, b"\x01", check_writable=False)
            subscribed = True
        time.sleep(0.01)
    network.disconnect()


if __name__ == "__main__":
    main()
