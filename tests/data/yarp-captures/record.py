#!/usr/bin/env python3
"""Records real YARP byte streams as test vectors (NAME.bin + NAME.txt with RANGE lines).

    record.py NAME_SERVER_PORT OUT_DIR KIND [ARGS]

Each capture is one TCP connection: the bytes this client wrote and the bytes YARP wrote,
concatenated in the order they went, with one RANGE line per run of one direction. The
client imitates YARP's own as YARP's source describes it (and as panoview's client does);
YARP accepting them (acking, answering, acting on them) is part of what a capture shows.

KIND:
  read PORT N CARRIER      reverse-connect to an output port (~r) and keep N messages
  write PORT BOTTLE_HEX    one data message ('D') to an input port, and its ack
  rpc PORT BOTTLE_HEX      one RPC ('d') and its reply, then the ack
Used by hand (the tests only read what it wrote); README.md beside it says what was run.
"""
import socket
import struct
import sys
import time


def ns_query(ns_port, port):
    s = socket.create_connection(("127.0.0.1", ns_port), timeout=3)
    s.sendall(("NAME_SERVER query %s\n" % port).encode())
    data = b""
    while b"*** end of message" not in data:
        chunk = s.recv(4096)
        if not chunk:
            break
        data += chunk
    s.close()
    for line in data.decode().splitlines():
        if line.startswith("registration "):
            w = line.split()
            return w[w.index("ip") + 1], int(w[w.index("port") + 1])
    raise SystemExit("record.py: %s is not registered" % port)


class Recorder:
    def __init__(self, host, port):
        self.s = socket.create_connection((host, port), timeout=3)
        self.chunks = []  # (from_client, bytes)

    def send(self, b):
        self.s.sendall(b)
        self.chunks.append((True, b))

    def recv_exact(self, n):
        got = b""
        while len(got) < n:
            c = self.s.recv(n - len(got))
            if not c:
                raise SystemExit("record.py: closed by YARP")
            got += c
        self.chunks.append((False, got))
        return got

    def save(self, out, name, what):
        merged = []
        for d, b in self.chunks:
            if merged and merged[-1][0] == d:
                merged[-1] = (d, merged[-1][1] + b)
            else:
                merged.append((d, b))
        allb = b"".join(b for _, b in merged)
        with open("%s/%s.bin" % (out, name), "wb") as f:
            f.write(allb)
        with open("%s/%s.txt" % (out, name), "w") as f:
            f.write("%s.bin -- %s\n\n" % (name, what))
            f.write("Recorded %s (UTC) by record.py; 'client' is record.py, 'server' is YARP.\n\n" %
                    time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()))
            off = 0
            for d, b in merged:
                f.write("RANGE %7d %7d  %s\n" % (off, len(b), "client->server" if d else "server->client"))
                off += len(b)
            f.write("total %d bytes\n" % off)


def header(carrier, name):
    spec = 131 if carrier == "tcp" else 3
    n = name.encode() + b"\0"
    return b"YA" + struct.pack("<i", 7777 + spec) + b"RP" + struct.pack("<i", len(n)) + n


def message(key, blocks):
    cmd = struct.pack("<i", 0) + b"~" + key + b"\0\x01"
    blocks = [cmd] + blocks
    b = b"YA" + struct.pack("<i", 10) + b"RP" + bytes([len(blocks), 1]) + b"\xff" * 8
    for x in blocks:
        b += struct.pack("<i", len(x))
    b += struct.pack("<i", 0)
    return b + b"".join(blocks)


def read_message(r):
    head = r.recv_exact(8)
    n = struct.unpack("<i", head[2:6])[0]
    if n != 10:
        return None
    index = r.recv_exact(10)
    blocks, replies = index[0], index[1]
    lens = struct.unpack("<%di" % (blocks + replies), r.recv_exact(4 * (blocks + replies)))
    r.recv_exact(sum(lens[:blocks]))
    return True


def main():
    ns_port, out, kind = int(sys.argv[1]), sys.argv[2], sys.argv[3]
    port = sys.argv[4]
    host, p = ns_query(ns_port, port)
    r = Recorder(host, p)
    if kind == "read":
        n, carrier = int(sys.argv[5]), sys.argv[6]
        name = sys.argv[7]
        r.send(header(carrier, "/panoview/capture"))
        r.recv_exact(8)
        r.send(message(b"r", []))
        if carrier == "tcp":
            r.recv_exact(8)  # the ack of ~r
        for _ in range(n):
            read_message(r)
            if carrier == "tcp":
                r.send(b"YA\0\0\0\0RP")
        r.save(out, name, "%d messages from %s over %s by a reverse connection (~r)" % (n, port, carrier))
    elif kind in ("write", "rpc"):
        payload, name = bytes.fromhex(sys.argv[5]), sys.argv[6]
        r.send(header("tcp", "/panoview/capture"))
        r.recv_exact(8)
        r.send(message(b"D" if kind == "write" else b"d", [payload]))
        if kind == "rpc":
            # The reply is a bare bottle, then the ack: read until the line is quiet.
            r.s.settimeout(1.0)
            try:
                while True:
                    c = r.s.recv(4096)
                    if not c:
                        break
                    r.chunks.append((False, c))
            except socket.timeout:
                pass
        else:
            r.recv_exact(8)
        r.save(out, name, "one %s message to %s" % ("RPC ('d')" if kind == "rpc" else "data ('D')", port))
    r.s.close()


if __name__ == "__main__":
    main()
