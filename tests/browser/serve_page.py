#!/usr/bin/python3
"""The page of `nigori serve` in headless Chromium, driven through the DevTools protocol.

Loads the page for a short turbid case, sees the frame (pixels of the colour map), runs 0.1 s
with the page's run button, sees the plots update, keeps a checkpoint and branches Model-1 from
it with the page's branch form, runs the branch on, and compares its state hash with
`nigori branch` from the same checkpoint with the same --set. With --screenshot it saves a
picture of the page (docs/serve.png).

Needs Debian's chromium and python3-websocket (tools/install-deps --browser). Exit status 0 when
every check passes, 1 otherwise (each failure is printed).
"""
import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import urllib.request

import websocket

CASE = """schema_version = 1
name = "small_turbid_dam"
[particles]
spacing = 0.0146
[time]
end = 1.0
[output]
field_every = 0.025
diagnostics_every = 0.01
[[fluid]]
box = [0.0, 0.0, 0.146, 0.292]
concentration = 0.01
[[wall]]
points = [[0.0, 0.584], [0.0, 0.0], [0.584, 0.0], [0.584, 0.584]]
[[probe]]
kind = "front"
[sediment]
model = "model_2"
d50 = 1e-4
"""

failures = []


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)
    return ok


class Page:
    """One tab of Chromium over the DevTools protocol."""

    def __init__(self, ws_url):
        self.ws = websocket.create_connection(ws_url, timeout=60, suppress_origin=True)
        self.next = 0

    def call(self, method, **params):
        self.next += 1
        self.ws.send(json.dumps({"id": self.next, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == self.next:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def js(self, expression):
        r = self.call("Runtime.evaluate", expression=expression, returnByValue=True,
                      awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait(self, expression, what, timeout=120):
        end = time.time() + timeout
        while time.time() < end:
            try:
                if self.js(expression):
                    return True
            except RuntimeError:
                pass
            time.sleep(0.1)
        return check(False, f"{what} (waited {timeout} s for: {expression})")


def start_server(nigori, case, workdir):
    p = subprocess.Popen([nigori, "serve", case, "--port", "0"], cwd=workdir,
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    for line in p.stdout:
        print("serve: " + line.rstrip(), flush=True)
        m = re.search(r"serving on (http://\S+)", line)
        if m:
            return p, m.group(1)
    raise RuntimeError("nigori serve ended without serving")


def start_chromium(profile):
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise RuntimeError("no chromium: install it with tools/install-deps --browser")
    p = subprocess.Popen([exe, "--headless=new", "--no-sandbox", "--disable-gpu",
                          "--disable-dev-shm-usage", "--no-first-run", "--hide-scrollbars",
                          f"--user-data-dir={profile}", "--remote-debugging-port=0",
                          "--window-size=1500,1250", "about:blank"],
                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for line in p.stderr:
        m = re.search(r"DevTools listening on ws://([^/]+)/", line)
        if m:
            host = m.group(1)
            break
    else:
        raise RuntimeError("chromium ended without its DevTools address")
    for _ in range(100):
        targets = json.load(urllib.request.urlopen(f"http://{host}/json/list"))
        pages = [t for t in targets if t.get("type") == "page"]
        if pages:
            return p, pages[0]["webSocketDebuggerUrl"]
        time.sleep(0.1)
    raise RuntimeError("chromium has no page")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nigori", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--screenshot", help="save a PNG of the page here")
    a = ap.parse_args()
    nigori = os.path.abspath(a.nigori)
    shutil.rmtree(a.workdir, ignore_errors=True)
    os.makedirs(a.workdir)
    case = os.path.join(a.workdir, "turbid_dam.toml")
    with open(case, "w") as f:
        f.write(CASE)
    ckpt = os.path.join(a.workdir, "at01.ckpt")
    server, url = start_server(nigori, case, a.workdir)
    profile = tempfile.mkdtemp(prefix="nigori_chromium_")
    browser = None
    try:
        browser, ws = start_chromium(profile)
        page = Page(ws)
        page.call("Page.enable")
        page.call("Page.navigate", url=url)
        page.wait("document.readyState === 'complete' && state !== null", "the page loads")

        # The frame: pixels of the colour map.
        page.wait("document.getElementById('frame').naturalWidth > 0", "a frame is shown")
        coloured = page.js("""(() => {
            const img = document.getElementById('frame');
            const c = document.createElement('canvas');
            c.width = img.naturalWidth; c.height = img.naturalHeight;
            const g = c.getContext('2d'); g.drawImage(img, 0, 0);
            const d = g.getImageData(0, 0, c.width, c.height).data;
            let n = 0;
            for (let k = 0; k < d.length; k += 4) {
              const hi = Math.max(d[k], d[k+1], d[k+2]), lo = Math.min(d[k], d[k+1], d[k+2]);
              if (hi - lo > 40) n++;
            }
            return n / (c.width * c.height);
        })()""")
        check(coloured is not None and coloured > 0.01,
              f"the frame shows the colour map ({coloured:.3f} of its pixels coloured)")

        # Run 0.1 s from the page; the plots follow.
        rows0 = page.js("charts.plotEnergy.data.datasets.length ? "
                        "charts.plotEnergy.data.datasets[0].data.length : 0")
        page.js("document.getElementById('runUntil').value = '0.1';"
                "document.getElementById('runButton').click()")
        page.wait("state.running === null && currentBranch().time >= 0.0999", "the run reaches 0.1 s")
        page.wait("charts.plotEnergy.data.datasets[0].data.length >= 11", "the plots update")
        rows1 = page.js("charts.plotEnergy.data.datasets[0].data.length")
        check(rows1 > rows0, f"the kinetic-energy plot grew from {rows0} to {rows1} points")
        page.wait("document.getElementById('frame').dataset.step === String(currentBranch().step)",
                  "the frame follows the run")

        # A checkpoint and a branch from it with the page's form.
        page.js(f"document.getElementById('checkpointName').value = {json.dumps(ckpt)};"
                "document.getElementById('checkpointButton').click()")
        page.wait("state.checkpoints.length === 1", "the checkpoint appears")
        page.wait(f"[...document.getElementById('branchFrom').options].some(o => o.value === {json.dumps(ckpt)})",
                  "the checkpoint is offered in the branch form")
        page.js("document.getElementById('branchNew').value = 'm1';"
                f"document.getElementById('branchFrom').value = {json.dumps(ckpt)};"
                "const row = document.querySelector('#branchKeys .row');"
                "row.querySelector('.key').value = 'sediment.model';"
                "row.querySelector('.value').value = 'model_1';"
                "document.getElementById('branchButton').click()")
        page.wait("currentBranch() && currentBranch().name === 'm1'", "the new branch is current")
        page.js("document.getElementById('runUntil').value = '0.15';"
                "document.getElementById('runButton').click()")
        page.wait("state.running === null && currentBranch().time >= 0.1499 && currentBranch().hash",
                  "the branch runs to 0.15 s")
        m1 = page.js("JSON.stringify(currentBranch())")
        m1 = json.loads(m1) if m1 else {}
        tree = page.js("document.getElementById('tree').textContent")
        check("m1" in tree and "sediment.model" in tree, "the tree shows m1 and its change")
        page.wait("charts.plotFront.data.datasets.length > 0", "the front plot has a series")
        movie = page.js("""fetch(document.getElementById('downloadMovie').href)
            .then(r => r.arrayBuffer().then(b => [r.status, String.fromCharCode(...new Uint8Array(b).slice(4, 8))]))""")
        check(movie == [200, "ftyp"], f"the page's movie link gives an MP4 of the branch ({movie})")
        if a.screenshot:
            time.sleep(0.5)
            shot = page.call("Page.captureScreenshot", format="png")
            import base64
            with open(a.screenshot, "wb") as f:
                f.write(base64.b64decode(shot["data"]))
            print(f"wrote {a.screenshot}")
    finally:
        if browser is not None:
            browser.kill()
            browser.wait()
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            check(False, "nigori serve stops on SIGINT")
        shutil.rmtree(profile, ignore_errors=True)
    check(server.returncode == 0, f"nigori serve exits with 0 (got {server.returncode})")

    # The same branch by nigori branch.
    out = os.path.join(a.workdir, "branched")
    r = subprocess.run([nigori, "branch", ckpt, "-o", out, "--set", 'sediment.model="model_1"',
                        "--until", "0.15", "--threads", "1", "-q"],
                       capture_output=True, text=True)
    check(r.returncode == 0, "nigori branch runs: " + r.stdout + r.stderr)
    cks = sorted(os.listdir(os.path.join(out, "checkpoints")))
    info = json.loads(subprocess.run([nigori, "inspect", os.path.join(out, "checkpoints", cks[-1]),
                                      "--json"], capture_output=True, text=True).stdout)
    check(m1.get("hash") == info["state_hash"],
          f"the page's branch has the state hash of nigori branch ({m1.get('hash')} vs "
          f"{info['state_hash']})")
    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
