#!/usr/bin/python3
"""Loads an HTML page in headless Chromium and checks it: no console error, no uncaught script
exception, no failed resource load, every <img> decoded (complete and naturalWidth > 0).

Usage: scripts/check_page.py PAGE.html [--screenshot PNG] [--width W --height H] [--chromium EXE]
Writes: PNG with --screenshot (the first screen of the page, W x H CSS pixels); nothing else.
Prints one line per problem and exits 1 when there is any, 0 when the page is clean,
2 when the page or the browser cannot be used (one line `check_page: what`).

It drives Chromium through the DevTools protocol over --remote-debugging-pipe (file
descriptors 3 and 4, NUL-terminated JSON messages), Python's standard library only.
"""
import argparse
import base64
import json
import os
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.parse
import urllib.request

TIMEOUT_S = 60.0  # a page of a few dozen PNGs loads in < 2 s; 60 s is for a machine under load
SETTLE_S = 0.5  # after the load event, for late console messages of deferred scripts


class PageError(Exception):
    pass


class DevToolsPipe:
    """The browser end of --remote-debugging-pipe: commands out on fd 3, replies and events in on fd 4."""

    def __init__(self, exe, width, height, profile):
        to_chrome_r, self.to_chrome = os.pipe()
        self.from_chrome, from_chrome_w = os.pipe()

        def child_fds():  # the child's fd 3 reads our commands, fd 4 writes its messages
            os.setsid()  # its own process group: close() ends chromium's helper processes too
            r, w = os.dup(to_chrome_r), os.dup(from_chrome_w)
            os.dup2(r, 3)
            os.dup2(w, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        args = [exe, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                "--no-default-browser-check", "--disable-extensions", "--hide-scrollbars",
                "--remote-debugging-pipe", f"--user-data-dir={profile}",
                f"--window-size={width},{height}", "about:blank"]
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL, preexec_fn=child_fds, close_fds=False)
        os.close(to_chrome_r)
        os.close(from_chrome_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []

    def close(self):
        for fd in (self.to_chrome, self.from_chrome):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        # Chromium's helpers (zygote, utility, crashpad) can outlive the browser process for a
        # moment and still write into the profile; once the suite's report_browser failed when
        # removing the profile raced with them ("Directory not empty: 'Default'").
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            ready, _, _ = select.select([self.from_chrome], [], [], left)
            if not ready:
                return None
            chunk = os.read(self.from_chrome, 1 << 20)
            if not chunk:
                raise BrowserGone("chromium closed the DevTools pipe (did it start? try it by hand)")
            self.buffer += chunk
        raw, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(raw)

    def send(self, method, params=None, session=None, deadline=None):
        """Sends a command and returns its result; events read meanwhile go to self.events."""
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_chrome, json.dumps(msg).encode() + b"\0")
        deadline = deadline or time.monotonic() + TIMEOUT_S
        while True:
            reply = self._read_message(deadline)
            if reply is None:
                raise PageError(f"no answer to {method} within {TIMEOUT_S:.0f} s")
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise PageError(f"{method}: {reply['error'].get('message')}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method, deadline):
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method:
                    return self.events.pop(i)
            msg = self._read_message(deadline)
            if msg is None:
                return None
            self.events.append(msg)

    def drain(self, seconds):
        deadline = time.monotonic() + seconds
        while (msg := self._read_message(deadline)) is not None:
            self.events.append(msg)


# Lists every <img> with whether it decoded; run in the page after its load event.
IMAGES_JS = """JSON.stringify(Array.from(document.images).map(i => ({
  src: i.getAttribute('src'), complete: i.complete, width: i.naturalWidth})))"""


def problems_of_events(events):
    out = []
    for e in events:
        method, p = e.get("method"), e.get("params", {})
        if method == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            text = d.get("exception", {}).get("description") or d.get("text", "")
            first = (text.strip().splitlines() or ["?"])[0]
            out.append(f"script exception: {first} "
                       f"(line {d.get('lineNumber', -1) + 1})")
        elif method == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            args = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            out.append(f"console.{p['type']}: {args}")
        elif method == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
            entry = p["entry"]
            out.append(f"console error ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}".rstrip())
    return out


class Profile:
    """A temporary chromium profile folder, removed at exit; the removal is retried for a second
    (a helper process killed a moment ago may have been writing into it) and a folder that still
    cannot go is left in /tmp rather than failing the check of a clean page."""

    def __enter__(self):
        self.path = tempfile.mkdtemp(prefix="check_page_")
        return self.path

    def __exit__(self, *exc):
        for _ in range(10):
            shutil.rmtree(self.path, ignore_errors=True)
            if not os.path.exists(self.path):
                return False
            time.sleep(0.1)
        print(f"check_page: could not remove the profile {self.path}", file=sys.stderr)
        return False


class BrowserGone(PageError):
    """Chromium exited or broke the pipe before the check was done: the browser's failure, not the page's."""


def check(page, screenshot=None, width=1280, height=900, exe=None, attempts=2):
    """Returns the list of problems of PAGE (empty: clean); writes the screenshot if asked.
    A browser that dies or breaks the pipe mid-check is retried once, said on stderr (once the
    suite's report_browser exited 1 with nothing on stdout, its traceback lost: now it is kept)."""
    for attempt in range(1, attempts + 1):
        try:
            return check_once(page, screenshot, width, height, exe)
        except BrowserGone as e:
            if attempt == attempts:
                raise
            print(f"check_page: {e}; retrying with a new browser", file=sys.stderr)


def check_once(page, screenshot, width, height, exe):
    exe = exe or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        raise PageError("chromium not found (Debian: apt-get install chromium; scripts/install_deps.sh)")
    if not os.path.isfile(page):
        raise PageError(f"{page}: missing")
    url = "file://" + urllib.request.pathname2url(os.path.abspath(page))
    with Profile() as profile:
        pipe = DevToolsPipe(exe, width, height, profile)
        try:
            deadline = time.monotonic() + TIMEOUT_S
            target = pipe.send("Target.createTarget", {"url": "about:blank"}, deadline=deadline)["targetId"]
            session = pipe.send("Target.attachToTarget", {"targetId": target, "flatten": True},
                                deadline=deadline)["sessionId"]
            for domain in ("Page", "Runtime", "Log"):
                pipe.send(f"{domain}.enable", session=session, deadline=deadline)
            pipe.send("Emulation.setDeviceMetricsOverride",
                      {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
                      session=session, deadline=deadline)
            nav = pipe.send("Page.navigate", {"url": url}, session=session, deadline=deadline)
            if nav.get("errorText"):
                raise PageError(f"{page}: {nav['errorText']}")
            if pipe.wait_event("Page.loadEventFired", deadline) is None:
                raise PageError(f"{page}: no load event within {TIMEOUT_S:.0f} s")
            pipe.drain(SETTLE_S)
            result = pipe.send("Runtime.evaluate", {"expression": IMAGES_JS, "returnByValue": True},
                               session=session, deadline=deadline)
            images = json.loads(result["result"]["value"])
            problems = problems_of_events(pipe.events)
            problems += [f"image not loaded: {i['src']}" for i in images if not i["complete"] or i["width"] <= 0]
            if screenshot:
                shot = pipe.send("Page.captureScreenshot", {"format": "png"}, session=session, deadline=deadline)
                partial = screenshot + ".partial"
                with open(partial, "wb") as f:
                    f.write(base64.b64decode(shot["data"]))
                os.replace(partial, screenshot)
            pipe.send("Browser.close", deadline=deadline)
        except (OSError, ValueError, KeyError) as e:
            # A broken pipe or a truncated/odd reply: say what and how chromium ended, not a traceback.
            code = pipe.proc.poll()
            raise BrowserGone(f"DevTools exchange failed ({type(e).__name__}: {e}); chromium "
                              + ("still running" if code is None else f"exited with {code}")) from e
        finally:
            pipe.close()
    return problems, len(images)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("page")
    ap.add_argument("--screenshot")
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=900)
    ap.add_argument("--chromium")
    args = ap.parse_args(argv)
    try:
        problems, n_images = check(args.page, args.screenshot, args.width, args.height, args.chromium)
    except PageError as e:
        print(f"check_page: {e}", file=sys.stderr)
        return 2
    for p in problems:
        print(f"{args.page}: {p}")
    if not problems:
        print(f"{args.page}: loaded, {n_images} images, no console error")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
