#!/usr/bin/env python3
"""Opens an HTML report in headless Chromium and checks it as a reader's browser shows it.

usage: check_report.py CHROMIUM REPORT.html OUTDIR

Drives Chromium through the DevTools protocol over a pipe (--remote-debugging-pipe: no
port, no network, Python's standard library only). Checks that the page loads with no
console message of level error or warning, no uncaught exception and no log entry of level
error (a failed or blocked load is one); that it loads no resource at all (everything is in
the file); that every figure has a non-zero size on a desktop and on a phone-sized screen,
where the page does not scroll sideways; and that it prints (a PDF of at least one page).
Writes OUTDIR/report-desktop.png, OUTDIR/report-phone.png and OUTDIR/report.pdf, and one
line of JSON with what it measured. Exits non-zero, saying why, when a check fails.
"""

import base64
import json
import os
import subprocess
import sys
import tempfile
import time


class Browser:
    def __init__(self, exe, profile):
        # Pipes: we write commands to fd 3 of the child, read its answers from fd 4.
        cmd_r, self.cmd_w = os.pipe()
        self.ans_r, ans_w = os.pipe()

        def fds():
            a, b = os.dup(cmd_r), os.dup(ans_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        args = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-extensions",
            "--remote-debugging-pipe",
            f"--user-data-dir={profile}",
            "about:blank",
        ]
        self.proc = subprocess.Popen(
            args,
            preexec_fn=fds,
            pass_fds=(3, 4),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        os.close(cmd_r)
        os.close(ans_w)
        self.buf = b""
        self.next_id = 0
        self.events = []

    def _read_message(self, deadline):
        while b"\0" not in self.buf:
            if time.time() > deadline:
                raise TimeoutError("no answer from Chromium")
            chunk = os.read(self.ans_r, 1 << 16)
            if not chunk:
                raise RuntimeError("Chromium closed the pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None, timeout=60):
        self.next_id += 1
        mid = self.next_id
        m = {"id": mid, "method": method, "params": params or {}}
        if session:
            m["sessionId"] = session
        os.write(self.cmd_w, json.dumps(m).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            r = self._read_message(deadline)
            if r.get("id") == mid:
                if "error" in r:
                    raise RuntimeError(f"{method}: {r['error']}")
                return r.get("result", {})
            self.events.append(r)

    def wait_event(self, name, session, timeout=60):
        deadline = time.time() + timeout
        for i, e in enumerate(self.events):
            if e.get("method") == name and e.get("sessionId") == session:
                return self.events.pop(i)
        while True:
            e = self._read_message(deadline)
            if e.get("method") == name and e.get("sessionId") == session:
                return e
            self.events.append(e)

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()


PHONE_WIDTH = 390

FIGURES = """JSON.stringify({
  figures: Array.from(document.querySelectorAll('figure')).map(f => {
    const r = (f.querySelector('svg') || f).getBoundingClientRect();
    return [r.width, r.height];
  }),
  resources: performance.getEntriesByType('resource').map(e => e.name),
  scrollWidth: document.documentElement.scrollWidth,
  innerWidth: window.innerWidth,
  height: document.documentElement.scrollHeight,
  title: document.title,
  sections: document.querySelectorAll('section').length,
  tables: document.querySelectorAll('table').length,
})"""


def measure(b, session):
    r = b.send(
        "Runtime.evaluate",
        {"expression": FIGURES, "returnByValue": True},
        session,
    )
    return json.loads(r["result"]["value"])


def screenshot(b, session, path, width, height):
    shot = b.send(
        "Page.captureScreenshot",
        {
            "format": "png",
            "captureBeyondViewport": True,
            "clip": {"x": 0, "y": 0, "width": width, "height": height, "scale": 1},
        },
        session,
    )
    with open(path, "wb") as f:
        f.write(base64.b64decode(shot["data"]))


def main():
    exe, report, outdir = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    os.makedirs(outdir, exist_ok=True)
    failures = []
    with tempfile.TemporaryDirectory() as profile:
        b = Browser(exe, profile)
        try:
            target = b.send("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = b.send(
                "Target.attachToTarget", {"targetId": target, "flatten": True}
            )["sessionId"]
            for domain in ("Page", "Runtime", "Log"):
                b.send(f"{domain}.enable", session=session)
            b.send(
                "Emulation.setDeviceMetricsOverride",
                {"width": 1280, "height": 900, "deviceScaleFactor": 1, "mobile": False},
                session,
            )
            b.send("Page.navigate", {"url": "file://" + report}, session)
            b.wait_event("Page.loadEventFired", session)
            desktop = measure(b, session)
            screenshot(
                b,
                session,
                os.path.join(outdir, "report-desktop.png"),
                1280,
                min(desktop["height"], 16000),
            )
            # A phone: 390 CSS pixels wide.
            b.send(
                "Emulation.setDeviceMetricsOverride",
                {"width": PHONE_WIDTH, "height": 844, "deviceScaleFactor": 2, "mobile": True},
                session,
            )
            b.send("Page.reload", {}, session)
            b.wait_event("Page.loadEventFired", session)
            phone = measure(b, session)
            screenshot(b, session, os.path.join(outdir, "report-phone.png"), PHONE_WIDTH, 844)
            pdf = b.send("Page.printToPDF", {"printBackground": True}, session)
            data = base64.b64decode(pdf["data"])
            with open(os.path.join(outdir, "report.pdf"), "wb") as f:
                f.write(data)
            pages = data.count(b"/Type /Page") - data.count(b"/Type /Pages")
            # Let late messages arrive, then read every event collected.
            b.send("Runtime.evaluate", {"expression": "1"}, session)
        finally:
            b.close()
    problems = []
    for e in b.events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "warning", "assert"):
            problems.append(f"console {p['type']}: {p.get('args')}")
        elif m == "Runtime.exceptionThrown":
            problems.append(f"exception: {p.get('exceptionDetails')}")
        elif m == "Log.entryAdded" and p.get("entry", {}).get("level") in ("error", "warning"):
            problems.append(f"log {p['entry']['level']}: {p['entry'].get('text')}")
    failures += problems
    for name, m in (("desktop", desktop), ("phone", phone)):
        if not m["figures"]:
            failures.append(f"{name}: no figure")
        for i, (w, h) in enumerate(m["figures"]):
            if not (w > 0 and h > 0):
                failures.append(f"{name}: figure {i + 1} is {w} x {h}")
        if m["resources"]:
            failures.append(f"{name}: loaded {m['resources']}")
    # A page wider than the screen makes a phone zoom out (innerWidth grows with it).
    if phone["scrollWidth"] > PHONE_WIDTH or phone["innerWidth"] > PHONE_WIDTH:
        failures.append(
            f"phone: the page is {phone['scrollWidth']} px wide on a {PHONE_WIDTH} px screen"
        )
    if pages < 1:
        failures.append("print: no page")
    print(
        json.dumps(
            {
                "figures": len(desktop["figures"]),
                "desktop_figure_sizes": desktop["figures"],
                "phone_figure_widths": [w for w, _ in phone["figures"]],
                "phone_scroll_width": phone["scrollWidth"],
                "sections": desktop["sections"],
                "tables": desktop["tables"],
                "pdf_pages": pages,
                "console_problems": problems,
                "title": desktop["title"],
            }
        )
    )
    if failures:
        for f in failures:
            print("FAIL:", f, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
