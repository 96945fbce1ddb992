"""Headless Chromium (Debian's chromium) driven over the DevTools protocol, for flock-view's tests
and benchmark: one page, JavaScript evaluated in it, screenshots. The DevTools client is the
websockets library's synchronous client. Chromium runs with a throwaway profile; as root it
needs --no-sandbox."""
import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request

from websockets.sync.client import connect

CHROMIUM = os.environ.get("FLOCK_CHROMIUM", "/usr/bin/chromium")


class BrowserError(Exception):
    pass


class Browser:
    def __init__(self, width=1600, height=1000, start_timeout_s=25.0):
        if not os.access(CHROMIUM, os.X_OK):
            raise BrowserError("no chromium at %s (scripts/setup.sh installs Debian's chromium)" % CHROMIUM)
        self.profile = tempfile.mkdtemp(prefix="flock-view-chromium-")
        args = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--mute-audio", "--hide-scrollbars",
                "--disable-background-timer-throttling", "--disable-renderer-backgrounding",
                "--disable-backgrounding-occluded-windows",
                "--user-data-dir=" + self.profile, "--remote-debugging-port=0",
                "--window-size=%d,%d" % (width, height), "about:blank"]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.ws, self.next_id = None, 0
        self.exceptions = []  # uncaught JavaScript exceptions in the page, one line each
        try:
            self._attach(start_timeout_s)
        except Exception:
            self.close()
            raise

    def _attach(self, timeout_s):
        port_file = os.path.join(self.profile, "DevToolsActivePort")
        deadline = time.monotonic() + timeout_s
        while not os.path.exists(port_file) or os.path.getsize(port_file) == 0:
            if self.proc.poll() is not None:
                raise BrowserError("chromium exited with status %d at start" % self.proc.returncode)
            if time.monotonic() > deadline:
                raise BrowserError("timing: chromium did not open its DevTools port within %.0f s" % timeout_s)
            time.sleep(0.05)
        with open(port_file) as f:
            port = int(f.readline())
        while True:
            try:
                with urllib.request.urlopen("http://127.0.0.1:%d/json/list" % port, timeout=5) as r:
                    pages = [t for t in json.load(r) if t.get("type") == "page"]
                if pages:
                    break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise BrowserError("timing: chromium's DevTools listed no page within %.0f s" % timeout_s)
            time.sleep(0.05)
        self.ws = connect(pages[0]["webSocketDebuggerUrl"], max_size=2 ** 26, open_timeout=10)
        self.call("Page.enable")
        self.call("Runtime.enable")

    def call(self, method, timeout_s=20.0, **params):
        self.next_id += 1
        mid = self.next_id
        self.ws.send(json.dumps({"id": mid, "method": method, "params": params}))
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("timing: no DevTools answer to %s within %.0f s" % (method, timeout_s))
            msg = json.loads(self.ws.recv(timeout=left))
            if msg.get("method") == "Runtime.exceptionThrown":
                d = msg["params"]["exceptionDetails"]
                desc = (d.get("exception") or {}).get("description", d.get("text", ""))
                self.exceptions.append("%s:%s: %s" % (d.get("url", "?"), d.get("lineNumber"), desc.splitlines()[0]))
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError("%s: %s" % (method, msg["error"].get("message")))
                return msg.get("result", {})

    def goto(self, url):
        self.call("Page.navigate", url=url)

    def js(self, expression):
        """The value of a JavaScript expression in the page (JSON-able)."""
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise BrowserError("in the page: %s: %s" % (expression[:60], r["exceptionDetails"].get("text")))
        return r["result"].get("value")

    def wait_for(self, expression, timeout_s, what):
        """Polls until the expression is truthy; its value."""
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                v = self.js(expression)
            except BrowserError:
                v = None
            if v:
                return v
            if time.monotonic() > deadline:
                raise BrowserError("timing: %s not seen within %.0f s" % (what, timeout_s))
            time.sleep(0.05)

    def screenshot(self, path):
        r = self.call("Page.captureScreenshot", format="png")
        with open(path, "wb") as f:
            f.write(base64.b64decode(r["data"]))

    def close(self):
        if self.ws is not None:
            try:
                self.ws.close()
            except Exception:  # noqa: BLE001 - the browser is going anyway
                pass
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        shutil.rmtree(self.profile, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
