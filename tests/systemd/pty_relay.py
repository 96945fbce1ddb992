"""A serial port for flock@mavlink in the systemd e2e test: a pseudo-terminal whose other end is
relayed to and from a UDP peer (flock-sim-autopilot --out), as a USB-serial adapter carries an
autopilot's TELEM port. Writes the port's path to PATH_FILE once it is ready; runs until killed.
usage: pty_relay.py PATH_FILE LISTEN_PORT"""
import os
import pty
import select
import socket
import sys
import tty

master, slave = pty.openpty()
tty.setraw(slave)
port = os.ttyname(slave)
os.chmod(port, 0o660)  # read and write for its group (tty), as dialout has a real port
sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
sock.bind(("127.0.0.1", int(sys.argv[2])))
with open(sys.argv[1] + ".tmp", "w") as f:
    f.write(port + "\n")
os.replace(sys.argv[1] + ".tmp", sys.argv[1])
peer = None
while True:
    ready, _, _ = select.select([master, sock], [], [])
    if sock in ready:
        data, peer = sock.recvfrom(65536)
        os.write(master, data)
    if master in ready:
        try:
            data = os.read(master, 65536)
        except OSError:  # no reader on the port's side yet (the bridge restarting)
            continue
        if peer is not None:
            sock.sendto(data, peer)
