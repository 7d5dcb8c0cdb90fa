#!/usr/bin/env python3
"""The page of edwardsd in a real browser (server/README.md, "Page").

Starts edwardsd (temporary database, --token-file) and Debian's headless Chromium, driven over
the DevTools protocol on a pipe (--remote-debugging-pipe: no WebSocket library, nothing from a
registry). Submits two small jobs, loads the page, and checks as a person would: the jobs are
listed, the phi trace shows the first job's taps and grows while they arrive, the densities,
Q-lines and beta(phi) are drawn once there are enough taps, cancel without the token is refused
and with it works, and nothing is written to the console as an error. Saves screenshots in OUT.

usage: page_test.py BIN_DIR SOURCE_DIR OUT_DIR      exit 0 pass, 1 fail, 77 cannot run here
"""
import json
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request
import base64
import fcntl

SKIP = 77
CHROMIUM = os.environ.get("EDWARDS_CHROMIUM", "/usr/bin/chromium")
TOKEN = "page-test-token"


def log(*args):
    print("page_test:", *args, flush=True)


class Failure(Exception):
    pass


class Browser:
    """Chromium with the DevTools protocol on fds 3 (commands in) and 4 (replies out),
    messages separated by NUL bytes."""

    def __init__(self, profile):
        to_chrome_r, self._to_chrome = os.pipe()
        self._from_chrome, from_chrome_w = os.pipe()
        # Chromium's ends at fds 3 and 4 of the child, through bash's redirections (from
        # numbers above 9, so that neither redirection overwrites the other's source).
        r = fcntl.fcntl(to_chrome_r, fcntl.F_DUPFD_CLOEXEC, 10)
        w = fcntl.fcntl(from_chrome_w, fcntl.F_DUPFD_CLOEXEC, 10)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        args = [CHROMIUM, "--headless", "--remote-debugging-pipe", "--user-data-dir=" + profile,
                "--no-first-run", "--no-default-browser-check", "--disable-gpu",
                "--disable-extensions", "--disable-background-networking", "--disable-sync",
                "--disable-component-update", "--disable-dev-shm-usage", "--mute-audio",
                "--hide-scrollbars", "about:blank"]
        if os.geteuid() == 0:
            args.insert(1, "--no-sandbox")  # Chromium refuses to run as root with its sandbox
        os.makedirs(profile, exist_ok=True)
        self.stderr_path = os.path.join(profile, "chromium.stderr")
        shell = f'exec 3<&{r} 4>&{w} {r}<&- {w}>&-; exec "$@"'
        self.proc = subprocess.Popen(["/bin/bash", "-c", shell, "bash"] + args,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=open(self.stderr_path, "wb"), pass_fds=(r, w),
                                     start_new_session=True)
        to_chrome_r, from_chrome_w = r, w
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self._next_id = 0
        self._replies = {}
        self._cond = threading.Condition()
        self.events = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self):
        buf = b""
        while True:
            chunk = os.read(self._from_chrome, 1 << 16)
            if not chunk:
                break
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                if "id" in msg:
                    with self._cond:
                        self._replies[msg["id"]] = msg
                        self._cond.notify_all()
                else:
                    self.events.put(msg)
        with self._cond:
            self._replies[None] = {"error": {"message": "chromium closed the pipe"}}
            self._cond.notify_all()

    def send(self, method, params=None, session=None, timeout=30):
        self._next_id += 1
        mid = self._next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self._to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cond:
            while mid not in self._replies and None not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0:
                    raise Failure(f"{method}: no reply from chromium in {timeout} s")
                self._cond.wait(left)
            reply = self._replies.pop(mid, None) or self._replies[None]
        if "error" in reply:
            raise Failure(f"{method}: {reply['error'].get('message')}")
        return reply["result"]

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except Exception:
            pass
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait()


class Page:
    def __init__(self, browser):
        self.b = browser
        target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = browser.send("Target.attachToTarget",
                                    {"targetId": target, "flatten": True})["sessionId"]
        self.errors = []    # console errors, exceptions, failed loads, CSP violations
        self.allowed = []   # (regex) errors a step expects, e.g. the 401 of a refused cancel
        self.origin = None  # every request must go there (or be data:)
        self.requests = 0
        for domain in ("Runtime", "Log", "Page", "Network"):
            self.send(domain + ".enable")
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": 1400, "height": 1250, "deviceScaleFactor": 1, "mobile": False})

    def send(self, method, params=None, timeout=30):
        return self.b.send(method, params, self.session, timeout)

    def drain(self):
        while True:
            try:
                e = self.b.events.get_nowait()
            except queue.Empty:
                return
            method, p = e.get("method"), e.get("params", {})
            text = None
            if method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                text = "console." + p["type"] + ": " + " ".join(
                    str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            elif method == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                text = "exception: " + d.get("exception", {}).get("description", d.get("text", ""))
            elif method == "Log.entryAdded" and p["entry"].get("level") == "error":
                entry = p["entry"]
                text = f"{entry.get('source')}: {entry.get('text')} {entry.get('url', '')}"
            elif method == "Network.requestWillBeSent":
                self.requests += 1
                url = p["request"]["url"]
                if not (url.startswith(self.origin + "/") or url.startswith("data:")):
                    text = "a request outside the server: " + url
            if text is None:
                continue
            if any(re.search(a, text) for a in self.allowed):
                log("expected:", text)
            else:
                log("ERROR in the page:", text)
                self.errors.append(text)

    def eval(self, expression):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True})
        if "exceptionDetails" in r:
            raise Failure(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait(self, expression, what, seconds):
        deadline = time.monotonic() + seconds
        value = None
        while time.monotonic() < deadline:
            self.drain()
            value = self.eval(expression)
            if value:
                return value
            time.sleep(0.25)
        raise Failure(f"waited {seconds} s for {what}; last value {value!r}")

    def screenshot(self, path):
        data = self.send("Page.captureScreenshot", {"format": "png"})["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        log("screenshot:", path)


class Server:
    def __init__(self, bin_dir, tmp):
        token_file = os.path.join(tmp, "token")
        with open(token_file, "w") as f:
            f.write(TOKEN + "\n")
        self.log_path = os.path.join(tmp, "edwardsd.log")
        self.proc = subprocess.Popen(
            [os.path.join(bin_dir, "edwardsd"), "--db", os.path.join(tmp, "db.sqlite"), "--grpc",
             "127.0.0.1:0", "--http", "127.0.0.1:0", "--workers", "2", "--token-file", token_file],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=open(self.log_path, "wb"))
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            m = re.search(r"HTTP listening on (\S+)", open(self.log_path).read())
            if m:
                self.url = "http://" + m.group(1)
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        raise Failure("edwardsd did not start: " + open(self.log_path).read())

    def request(self, path, body=None, token=None):
        req = urllib.request.Request(self.url + path, data=body,
                                     method="POST" if body is not None else "GET")
        if token:
            req.add_header("Authorization", "Bearer " + token)
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read())

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def small_scene(source_dir, taps, seed):
    """The small scene of the tests (tests/integration/server_process.cpp): 30 grains."""
    with open(os.path.join(source_dir, "scenes/small/negative-g.json")) as f:
        s = json.load(f)
    s["name"] = f"page-test-{seed}"
    s["seed"] = seed
    s["grains"] = [{"count": 15, "sides": 10, "circumradius": 0.009},
                   {"count": 15, "sides": 10, "circumradius": 0.00636}]
    s["box"]["width"] = 0.1
    s["measure"]["test_volume"] = {"x": 0.025, "y": 0.015, "size": 0.05}
    s["protocol"].update(taps=taps, period=0.5, pulse_accel=15, settle="fixed",
                         preparation_time=1.0)
    s["checkpoint_every"] = 10
    return json.dumps(s).encode()


def run(bin_dir, source_dir, out_dir, tmp):
    server = Server(bin_dir, tmp)
    browser = None
    try:
        # Job 1 to watch to its end; job 2, too long to end during the test, to cancel from the
        # page. Both run at once (2 workers).
        j1 = server.request("/v1/jobs?label=test%3Dpage", small_scene(source_dir, 90, 1), TOKEN)
        j2 = server.request("/v1/jobs?label=test%3Dpage", small_scene(source_dir, 3000, 2), TOKEN)
        id1, id2 = j1["id"], j2["id"]
        log(f"edwardsd at {server.url}; jobs {id1} and {id2}")

        browser = Browser(os.path.join(tmp, "profile"))
        try:
            version = browser.send("Browser.getVersion", timeout=60)
        except Failure as e:
            err = open(browser.stderr_path, errors="replace").read()[-2000:]
            log(f"chromium cannot run here ({e}): {err}")
            return SKIP
        log("browser:", version.get("product"))
        page = Page(browser)
        page.origin = server.url
        page.send("Page.navigate", {"url": f"{server.url}/#jobs={id1},{id2}"})

        # The jobs are listed, with state and progress.
        page.wait(f"document.querySelectorAll('#jobs tbody tr').length == 2", "two job rows", 30)
        # The trace shows job 1's taps, and grows while they arrive.
        taps = "Number(document.getElementById('trace').dataset.taps || 0)"
        first = page.wait(f"{taps} > 0 && {taps}", "the first taps in the trace", 120)
        grown = page.wait(f"{taps} > {first} && {taps}", "the trace to grow", 120)
        log(f"trace: {first} taps, then {grown}")
        # Job 2 (3000 taps) runs: its row has its progress and an ETA.
        row = json.loads(page.wait(
            f"(() => {{ const r = document.querySelector('#jobs tr[data-id=\"{id2}\"]');"
            " const c = [...r.cells].map(c => c.textContent);"
            " return c[4] === 'RUNNING' && c[7] &&"
            " JSON.stringify([c, r.querySelector('progress').value]); })()",
            "job 2 running with an ETA", 30))
        cells, progress = row
        if not re.fullmatch(r"(≈ )?[0-9.]+ (s|min|h|d)", cells[7]) or progress <= 0:
            raise Failure(f"job 2's row: {cells}, progress {progress}")
        if not re.fullmatch(rf"{progress} / 3000", cells[5]):
            raise Failure(f"job 2's taps cell {cells[5]!r}, progress {progress}")
        log(f"job 2: {cells[5]} taps, ETA {cells[7]}")
        # Polls asked for while one runs (here: the label filter changed, three times in a row,
        # as a quick typist does) must not fetch the same taps twice: checked at the end.
        for _ in range(4):
            page.eval("for (let i = 0; i < 3; ++i) document.getElementById('label-filter')"
                      ".dispatchEvent(new Event('change')); true")
            time.sleep(0.6)
        page.wait("document.querySelector('#trace canvas') !== null", "the trace's canvas", 10)
        page.screenshot(os.path.join(out_dir, "page-running.png"))

        # The analysis charts, once both jobs have 50 taps: densities, Q-lines, beta(phi).
        page.wait("['density','qlines','beta'].every(id => "
                  "document.querySelector('#' + id + ' canvas'))", "the analysis charts", 240)
        # Each chart's every series has its colour and data (a fitted Q-line is two points).
        charts = json.loads(page.eval(
            "JSON.stringify(Object.entries(state.charts).map(([k, c]) => [k, c.series.slice(1)"
            ".map((s, i) => [s.label, s.stroke(c, i + 1), c.data[i + 1].filter(v => v != null)"
            ".length])]))"))
        if sorted(k for k, _ in charts) != ["beta", "density", "qlines", "trace"]:
            raise Failure(f"charts: {charts}")
        for key, series in charts:
            for label, stroke, points in series:
                if not stroke or points < (2 if label == "fit" else 1):
                    raise Failure(f"chart {key}, series {label}: colour {stroke}, {points} points")
        log("charts:", ", ".join(f"{k} ({len(s)} series)" for k, s in charts))
        note = page.eval("document.getElementById('analysis-note').textContent")
        if "reference job" not in note:
            raise Failure("analysis note: " + note)
        legend = page.eval("document.getElementById('density').textContent")
        for job in (id1, id2):
            if f"job {job}" not in legend:
                raise Failure(f"density legend without job {job}: {legend!r}")

        # Cancel without the token: refused (401), shown on the page, nothing changes.
        row2 = f"document.querySelector('#jobs tr[data-id=\"{id2}\"] button')"
        page.allowed.append(r"status of 401")
        page.eval(f"{row2}.click(); {row2}.click(); true")
        page.wait("document.getElementById('action-message').textContent.includes('token')",
                  "the page to say a token is needed", 20)
        page.drain()
        page.allowed.clear()
        state = server.request(f"/v1/jobs/{id2}")["state"]
        if state in ("CANCELLED",):
            raise Failure("job 2 was cancelled without the token")
        # With the token typed in: cancelled.
        page.eval("document.getElementById('token').focus(); true")
        page.send("Input.insertText", {"text": TOKEN})
        page.eval("document.getElementById('token').blur(); true")  # its change event
        if page.eval("sessionStorage.getItem('edwards.token')") != TOKEN:
            raise Failure("the token was not kept in sessionStorage")
        page.wait(f"{row2} !== null", "job 2's cancel button", 10)
        page.eval(f"{row2}.click(); {row2}.click(); true")
        deadline = time.monotonic() + 30
        while server.request(f"/v1/jobs/{id2}")["state"] != "CANCELLED":
            if time.monotonic() > deadline:
                raise Failure("job 2 not cancelled with the token")
            time.sleep(0.2)
        page.wait(f"document.querySelector('#jobs tr[data-id=\"{id2}\"]').textContent"
                  ".includes('CANCELLED')", "the page to show job 2 cancelled", 20)
        page.wait(f"document.querySelector('#jobs tr[data-id=\"{id1}\"]').textContent"
                  ".includes('SUCCEEDED')", "job 1 to end", 240)
        # Every stored tap of both ended jobs is in the trace.
        stored = sum(len(server.request(f"/v1/jobs/{j}/taps")["taps"]) for j in (id1, id2))
        try:
            final = page.wait(f"{taps} == {stored} && {taps}",
                              f"the trace to hold all {stored} taps", 20)
        except Failure as e:
            raise Failure(f"{e}: the trace holds {page.eval(taps)}")
        # Both ended: the analysis is of every tap (no 10 s wait for the last ones).
        note = "document.getElementById('analysis-note').textContent"
        try:
            page.wait(f"{note}.startsWith('{stored} taps')",
                      f"the analysis of all {stored} taps", 10)
        except Failure as e:
            raise Failure(f"{e}: {page.eval(note)!r}")
        page.drain()
        page.screenshot(os.path.join(out_dir, "page.png"))
        log(f"trace at the end: {final} taps; {page.requests} requests, all to edwardsd")
        if page.errors:
            raise Failure(f"{len(page.errors)} errors in the page: {page.errors}")
        return 0
    finally:
        if browser:
            browser.close()
        server.stop()


def main():
    if len(sys.argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    bin_dir, source_dir, out_dir = sys.argv[1:]
    if not os.access(CHROMIUM, os.X_OK):
        log(f"skipped: no {CHROMIUM} (Debian's chromium; scripts/setup installs it)")
        return SKIP
    os.makedirs(out_dir, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="edwards-page-")
    try:
        rc = run(bin_dir, source_dir, out_dir, tmp)
    except Failure as e:
        log("FAILED:", e)
        log("edwardsd log:", open(os.path.join(tmp, "edwardsd.log")).read()[-3000:])
        rc = 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    log("passed" if rc == 0 else "skipped" if rc == SKIP else "failed")
    return rc


if __name__ == "__main__":
    sys.exit(main())
