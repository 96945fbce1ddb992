"""flock-view: the flock's LCM traffic, live or from a log, on a web page (docs/man/flock-view.1).

One asyncio loop: LCM's socket (live) or the log's player feed the Flock state (intake.py); at most
--max-rate frames a second go to each browser over a WebSocket, each the delta since the last one.
A browser still busy with the previous frame skips frames (counted, shown) and then gets the whole
state, so a burst never queues up behind a slow page. The page and its assets are files of
static/, served by the same server (no network beyond 127.0.0.1 is needed)."""
import argparse
import asyncio
import ctypes
import json
import math
import os
import signal
import socket
import sys
import time

from websockets.asyncio.server import serve
from websockets.datastructures import Headers
from websockets.http11 import Response

from flock import cli
from flock.view.geo import Origin
from flock.view.intake import Flock
from flock.view.logfile import Recording

STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")
TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
         ".css": "text/css; charset=utf-8", ".png": "image/png", ".svg": "image/svg+xml"}
CLONE_NEWNET = 0x40000000
MIN_SPEED, MAX_SPEED = 0.1, 1000.0


class ViewError(cli.Refusal):
    """A start-up error of the environment (LCM, the socket, the namespace): one line, EXIT_IO."""

    def __init__(self, message):
        super().__init__(message, cli.EXIT_IO)


def static_files():
    files = {}
    for name in sorted(os.listdir(STATIC)):
        ext = os.path.splitext(name)[1]
        if ext in TYPES:
            with open(os.path.join(STATIC, name), "rb") as f:
                files["/" + name] = (TYPES[ext], f.read())
    files["/"] = files["/index.html"]
    return files


class Player:
    """A log played against the wall clock: play, pause, speed, seek."""

    def __init__(self, recording, flock, speed, playing):
        self.rec, self.flock = recording, flock
        self.speed, self.playing = speed, playing
        self.t = recording.t0   # log time shown, us
        self.index = 0          # events applied
        self.ended = False
        self.advance(0.0)

    def advance(self, wall_dt):
        if self.playing and not self.ended:
            self.t = min(self.t + wall_dt * self.speed * 1e6, self.rec.t1)
        stop = self.rec.index_at(self.t)
        if stop > self.index:
            self.rec.feed(self.flock, self.index, stop)
            self.index = stop
        if self.index >= len(self.rec.events) and not self.ended:
            self.ended = True
            self.flock.note("end of log" + ("; the log is " + self.rec.problem if self.rec.problem else ""))

    def seek(self, t_us):
        self.flock.reset()
        self.t = min(max(float(t_us), self.rec.t0), self.rec.t1)
        self.index, self.ended = 0, False
        self.advance(0.0)

    def status(self):
        return {"mode": "log", "t0": self.rec.t0, "t1": self.rec.t1, "t": self.t, "playing": self.playing,
                "speed": self.speed, "ended": self.ended, "problem": self.rec.problem,
                "index": self.index, "n_events": len(self.rec.events)}


class View:
    def __init__(self, flock, max_rate_hz, player=None, lcm_url=None):
        self.flock, self.player, self.lcm_url = flock, player, lcm_url
        self.period = 1.0 / max_rate_hz
        self.clients, self.busy, self.needs_full = set(), set(), set()
        self.skipped = 0
        self.last_flush = 0.0
        self.scheduled = None
        self.loop = None
        self.last_live_utime = None

    # -------------------------------------------------------------- frames to the browsers

    def status(self):
        if self.player is not None:
            return self.player.status()
        return {"mode": "live", "url": self.lcm_url, "t": self.last_live_utime}

    def schedule(self):
        if self.scheduled is None:
            delay = max(0.0, self.last_flush + self.period - self.loop.time())
            self.scheduled = self.loop.call_later(delay, self.flush)

    def flush(self):
        self.scheduled = None
        self.last_flush = self.loop.time()
        delta = self.flock.take_delta()
        full = None
        for ws in list(self.clients):
            if ws in self.busy:
                if delta is not None:
                    self.skipped += 1
                    self.needs_full.add(ws)
                continue
            if ws in self.needs_full:
                if full is None:
                    full = self.encode(self.flock.full())
                self.needs_full.discard(ws)
                self.send(ws, full)
            elif delta is not None:
                self.send(ws, self.encode(delta))

    def encode(self, frame):
        frame["player"] = self.status()
        frame["skipped"] = self.skipped
        frame["sent_us"] = int(time.time() * 1e6)  # the page splits its latency into server and browser
        return json.dumps(frame, allow_nan=False, separators=(",", ":"))

    def send(self, ws, text):
        self.busy.add(ws)
        self.loop.create_task(self._send(ws, text))

    async def _send(self, ws, text):
        try:
            await ws.send(text)
        except Exception:  # noqa: BLE001 - a browser that went away; its handler cleans up
            pass
        finally:
            self.busy.discard(ws)
            if ws in self.needs_full:
                self.schedule()

    # -------------------------------------------------------------- the browsers' requests

    async def handler(self, ws):
        self.clients.add(ws)
        self.needs_full.add(ws)
        self.schedule()
        try:
            async for text in ws:
                self.command(text)
        finally:
            self.clients.discard(ws)
            self.needs_full.discard(ws)

    def command(self, text):
        """play, pause, speed VALUE, seek T (us of log time); live data has no controls."""
        try:
            req = json.loads(text)
            cmd = req.get("cmd")
        except (ValueError, AttributeError):
            return
        p = self.player
        if p is None:
            return
        if cmd == "play":
            if p.ended:
                p.seek(p.rec.t0)
                self.needs_full |= self.clients
            p.playing = True
        elif cmd == "pause":
            p.playing = False
        elif cmd == "speed" and isinstance(req.get("value"), (int, float)) and math.isfinite(req["value"]):
            p.speed = min(max(float(req["value"]), MIN_SPEED), MAX_SPEED)
        elif cmd == "seek" and isinstance(req.get("t"), (int, float)) and math.isfinite(req["t"]):
            p.seek(req["t"])
            self.needs_full |= self.clients
        self.flock._dirty.add("player")
        self.schedule()

    # -------------------------------------------------------------- sources

    async def play_log(self):
        last = self.loop.time()
        while True:
            await asyncio.sleep(0.02)
            now = self.loop.time()
            before = (self.player.index, self.player.t)
            self.player.advance(now - last)
            last = now
            if (self.player.index, self.player.t) != before or self.flock.pending():
                self.flock._dirty.add("player")
                self.schedule()

    def join_lcm(self, url):
        import lcm
        try:
            lc = lcm.LCM(url)
        except (IOError, OSError, RuntimeError, ValueError) as e:
            raise ViewError("cannot join LCM at '%s': %s" % (url, e)) from None

        def on_message(channel, data):
            self.flock.ingest(channel, data)
            st = self.flock.aircraft
            if st:
                self.last_live_utime = max(a["state"]["utime"] for a in st.values())
            self.schedule()

        lc.subscribe(".*", on_message)
        self.loop.add_reader(lc.fileno(), lc.handle)
        return lc


def listen_socket(host, port, netns):
    """The HTTP socket, bound in network namespace NETNS (a path such as /proc/PID/ns/net) if
    given: a socket stays in the namespace it was made in, so the page can be served to the
    host while LCM is joined inside a private namespace (flock-bench run --view)."""
    own = None
    if netns:
        libc = ctypes.CDLL(None, use_errno=True)
        try:
            own = os.open("/proc/self/ns/net", os.O_RDONLY)
            target = os.open(netns, os.O_RDONLY)
        except OSError as e:
            raise ViewError("cannot open network namespace '%s': %s" % (netns, e.strerror)) from None
        if libc.setns(target, CLONE_NEWNET) != 0:
            err = ctypes.get_errno()
            raise ViewError("cannot enter network namespace '%s': %s (needs CAP_SYS_ADMIN, e.g. root)"
                            % (netns, os.strerror(err)))
        os.close(target)
    try:
        sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
        sock.listen(16)
    except OSError as e:
        raise ViewError("cannot listen on %s:%d: %s" % (host, port, e.strerror)) from None
    finally:
        if own is not None:
            if libc.setns(own, CLONE_NEWNET) != 0:
                raise ViewError("cannot return to the own network namespace")
            os.close(own)
    return sock


def parse_annulus(text):
    try:
        a, b = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError("expected A,B in metres, e.g. 80,120") from None
    if not (math.isfinite(a) and math.isfinite(b) and 0 <= a <= b <= 1e5):
        raise argparse.ArgumentTypeError("expected 0 <= A <= B <= 100000 m")
    return [a, b]


def parse_args(argv):
    p = cli.Parser(prog="flock-view", description="The flock's LCM traffic, live or from an "
                                "LCM log, on a web page at http://127.0.0.1:PORT/ (docs/man/flock-view.1).")
    p.add_argument("log", nargs="?", help="LCM event log to play (default: join the live LCM network)")
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0",
                   help="live: the LCM provider to join (default %(default)s)")
    p.add_argument("-p", "--port", type=cli.integer(0, 65535), default=8470, help="HTTP port (default %(default)s; 0: any free)")
    p.add_argument("--bind", default="127.0.0.1", help="address to serve on (default %(default)s)")
    p.add_argument("--http-netns", help="serve from this network namespace (e.g. /proc/PID/ns/net)")
    p.add_argument("--leader", type=int, default=0, help="leader id when no FLOCK_BENCH_INFO says (default 0)")
    p.add_argument("--annulus", type=parse_annulus, help="A,B: the annulus radii (m) when no FLOCK_BENCH_INFO says")
    p.add_argument("--origin", help="LAT,LON,ALT: the local frame's geodetic origin, as flock-mavlink's --origin "
                   "(the page then shows latitudes and longitudes)")
    p.add_argument("--speed", type=cli.number(MIN_SPEED, MAX_SPEED), default=1.0, help="log: playback speed (default 1)")
    p.add_argument("--paused", action="store_true", help="log: start paused")
    p.add_argument("--max-rate", type=cli.number(1, 1000), default=60.0, help="frames per second to a page at most (default 60)")
    return p.parse_args(argv)


async def run(args):
    files = static_files()

    def process_request(connection, request):
        path = request.path.split("?", 1)[0]
        if path == "/ws":
            return None
        if path not in files:
            return connection.respond(404, "not found\n")
        ctype, body = files[path]
        return Response(200, "OK", Headers([("Content-Type", ctype), ("Content-Length", str(len(body))),
                                            ("Cache-Control", "no-store")]), body)

    origin = Origin(args.origin) if args.origin else None
    flock = Flock(leader_id=args.leader, annulus=args.annulus, origin=origin)
    player = None
    if args.log:
        player = Player(Recording.from_file(args.log), flock, args.speed, not args.paused)
    sock = listen_socket(args.bind, args.port, args.http_netns)
    view = View(flock, args.max_rate, player, None if args.log else args.lcm_url)
    view.loop = asyncio.get_running_loop()
    lc = None if args.log else view.join_lcm(args.lcm_url)
    async with serve(view.handler, sock=sock, process_request=process_request, compression=None,
                     max_size=2 ** 16, ping_interval=None):
        stop = asyncio.get_running_loop().create_future()
        for sig in (signal.SIGINT, signal.SIGTERM):
            view.loop.add_signal_handler(sig, lambda: stop.done() or stop.set_result(None))
        port = sock.getsockname()[1]
        source = "log %s" % args.log if args.log else "live %s" % args.lcm_url
        print("flock-view: http://%s:%d/ (%s)" % (args.bind, port, source), flush=True)
        work = view.loop.create_task(view.play_log()) if player is not None else None
        await stop
        if work is not None:
            work.cancel()
    del lc


def run_args(argv):
    """The exit status follows docs/architecture.md: 2 a wrong command line (cli.Parser, a bad
    --origin), 3 a log that cannot be read, 4 the environment (LCM, the socket, the namespace,
    the geodetic library); 0 after SIGINT or SIGTERM."""
    args = parse_args(argv)
    try:
        asyncio.run(run(args))
    except KeyboardInterrupt:
        pass
    return cli.EXIT_OK


def main(argv=None):
    return cli.run_main("flock-view", run_args, argv)


if __name__ == "__main__":
    sys.exit(main())
