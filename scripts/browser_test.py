#!/usr/bin/env python3
"""plan.html in a real browser: headless Chromium driven over the Chrome DevTools Protocol
(websocket-client, loopback only; the browser resolves no host names), no network.

Opens the main job's plan.html and fails on any console error, uncaught exception or failed
request, or any request that is not the file itself or an inlined data: URI; checks that the
layer toggles, the hover readout and the profile exist and respond: toggling the descent and
ascent layers changes the map's pixels where a waypoint is drawn; hovering a waypoint shows its
tension, which must equal plan.json's (to the report's 0.01 N rounding), and the cursor's
coordinates there are the waypoint's (plan.geojson's on a georeferenced DEM) in the frame the
page names; hovering the profile moves the readout; plan.json's warnings are listed above the
map as text (no list when there are none); a page without the reachable sets (a report rebuilt
from plan.json) says so; and saves a screenshot.

Usage: browser_test.py PLAN_DIR [SCREENSHOT.png]   (PLAN_DIR holds plan.html and plan.json)
Exit: 0 pass, 1 fail, 2 no Chromium (the caller decides whether that is a failure).
"""

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request

try:
    import websocket  # websocket-client
except ImportError:  # pragma: no cover - reported, not hidden
    print("browser test: the websocket-client package is missing", file=sys.stderr)
    sys.exit(2)


def chromium_binary():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Page:
    def __init__(self, ws):
        self.ws = ws
        self.next_id = 0
        self.events = []

    def call(self, method, **params):
        self.next_id += 1
        my_id = self.next_id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        while True:
            msg = json.loads(self.ws.recv())
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise RuntimeError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            self.events.append(msg)

    def pump(self, seconds):
        """Collects events for `seconds`."""
        end = time.time() + seconds
        self.ws.settimeout(0.1)
        while time.time() < end:
            try:
                self.events.append(json.loads(self.ws.recv()))
            except websocket.WebSocketTimeoutException:
                pass
        self.ws.settimeout(30)

    def wait_for(self, method, seconds=30):
        end = time.time() + seconds
        seen = 0
        while time.time() < end:
            for e in self.events[seen:]:
                if e.get("method") == method:
                    return e
            seen = len(self.events)
            self.pump(0.2)
        raise RuntimeError(f"no {method} within {seconds} s")

    def js(self, expr):
        r = self.call("Runtime.evaluate", expression=expr, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expr}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def mouse(self, kind, x, y, button="none", clicks=0):
        self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button=button, clickCount=clicks)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 1
    plan_dir = os.path.abspath(sys.argv[1])
    shot = sys.argv[2] if len(sys.argv) > 2 else os.path.join(plan_dir, "plan-html.png")
    html = os.path.join(plan_dir, "plan.html")
    plan = json.load(open(os.path.join(plan_dir, "plan.json")))
    binary = chromium_binary()
    if binary is None:
        print("browser test: no Chromium on this machine", file=sys.stderr)
        return 2
    failures = []
    checks = 0

    def check(ok, what):
        nonlocal checks
        checks += 1
        print(("ok   " if ok else "FAIL ") + what)
        if not ok:
            failures.append(what)

    profile = tempfile.mkdtemp(prefix="axel-chromium-")
    proc = subprocess.Popen(
        [
            binary, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--disable-extensions", "--disable-background-networking", "--disable-sync",
            "--host-resolver-rules=MAP * ~NOTFOUND", "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0", f"--user-data-dir={profile}",
            "--window-size=1400,1100", "about:blank",
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        port_file = os.path.join(profile, "DevToolsActivePort")
        for _ in range(300):
            if os.path.exists(port_file) and open(port_file).read().count("\n") >= 1:
                break
            time.sleep(0.1)
        port = int(open(port_file).read().split("\n")[0])
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list"))
        page_t = next(t for t in targets if t["type"] == "page")
        ws = websocket.create_connection(page_t["webSocketDebuggerUrl"], timeout=30,
                                         suppress_origin=True)
        page = Page(ws)
        for domain in ("Runtime", "Log", "Network", "Page"):
            page.call(f"{domain}.enable")
        page.call("Emulation.setDeviceMetricsOverride", width=1400, height=1100,
                  deviceScaleFactor=1, mobile=False)
        url = "file://" + html
        page.call("Page.navigate", url=url)
        page.wait_for("Page.loadEventFired")
        page.pump(1.0)

        n_layers = page.js("document.querySelectorAll('#layers input').length")
        check(n_layers >= 8, f"the layer list has {n_layers} toggles (>= 8)")
        count = page.js("window.axelReport.waypointCount")
        n_plan = len(plan["descent"]) + len(plan["ascent"])
        check(count == n_plan, f"the report holds {count} waypoints, plan.json {n_plan}")
        check(page.js("document.querySelectorAll('#panel option').length") >= 3,
              "the profile offers >= 3 panels")
        # A page without the reachable sets' layers (a report rebuilt from plan.json, which does
        # not carry them) says so among its facts; one with them does not.
        keys = page.js("D.terrain ? D.terrain.images.map((im) => im.key) : []")
        facts = page.js("document.getElementById('facts').textContent")
        no_reach = not any(k in keys for k in ("sleeve", "descent_set", "reach_even", "reach_odd"))
        check(("reachable sets not drawn" in facts) == no_reach,
              f"the facts say the reachable sets are not drawn exactly when they are not ({keys})")
        # The plan's warnings above the map, as text, each once; no list when there are none.
        shown = page.js("Array.from(document.querySelectorAll('#warnings li')).map((li) => li.textContent)")
        visible = page.js("(() => { const b = document.getElementById('warnings').getBoundingClientRect();"
                          " return b.width > 0 && b.height > 0; })()")
        want = ["warning: " + w for w in plan["warnings"]]
        check(shown == want and visible == bool(want),
              f"the page shows plan.json's {len(want)} warning(s) above the map: {shown}, visible {visible}")

        # Toggle: a descent waypoint's map pixel changes when descent and ascent are hidden.
        k = len(plan["descent"]) // 2
        x, y = page.js(f"window.axelReport.screenOf({k})")
        pixel = (f"(() => {{ const c = document.getElementById('map'), r = c.getBoundingClientRect();"
                 f" return Array.from(c.getContext('2d').getImageData({x} - r.left, {y} - r.top, 1, 1).data); }})()")
        before = page.js(pixel)
        for key in ("descent", "ascent"):
            box = page.js(f"(() => {{ const b = document.querySelector('#layers input[data-layer={key}]')"
                          f".getBoundingClientRect(); return [b.left + b.width / 2, b.top + b.height / 2]; }})()")
            page.mouse("mousePressed", box[0], box[1], "left", 1)
            page.mouse("mouseReleased", box[0], box[1], "left", 1)
        hidden = page.js("window.axelReport.layers()")
        check(hidden["descent"] is False and hidden["ascent"] is False,
              "clicking the descent and ascent toggles turns them off")
        after = page.js(pixel)
        check(before != after, f"the map at waypoint {k} changes when they are hidden: {before} -> {after}")
        for key in ("descent", "ascent"):
            page.js(f"document.querySelector('#layers input[data-layer={key}]').click()")
        check(page.js(pixel) == before, "and comes back when they are shown again")

        # Hover: the readout's tension is plan.json's.
        page.mouse("mouseMoved", x, y)
        page.pump(0.3)
        ro = page.js("Object.assign({}, document.getElementById('readout').dataset)")
        check("leg" in ro, f"hovering waypoint {k} fills the readout: {ro}")
        if "leg" in ro:
            want = plan[ro["leg"]][int(ro["legIndex"])]["tension_n"]
            got = float(ro["tension"])
            check(abs(got - want) <= 0.005 + 1e-9,
                  f"the readout's tension {got} N is plan.json's {ro['leg']}[{ro['legIndex']}] {want:.4f} N")
            text = page.js("document.getElementById('readout').textContent")
            check(f"{want:.2f}" in text, f"the readout shows {want:.2f} N")
        # The cursor's coordinates under the map, at waypoint k: its point in the page's frame,
        # taken from another writer — plan.geojson's (map coordinates) on a georeferenced DEM,
        # plan.json's (the DEM frame) otherwise — to a screen pixel's metres and the 0.1 m shown.
        frame = page.js("D.frame")
        want = plan["descent"][k]["point"]
        geojson = os.path.join(plan_dir, "plan.geojson")
        if frame["map"] and not os.path.exists(geojson):
            check(False, f"plan.geojson beside plan.html, to check the cursor in map coordinates ({geojson})")
            want = None
        elif frame["map"]:
            feats = [f for f in json.load(open(geojson))["features"]
                     if f["properties"].get("kind") == "descent_waypoint"]
            want = feats[k]["geometry"]["coordinates"]
        text = page.js("document.getElementById('cursor').textContent")
        names = frame["names"]
        try:
            a, b = text.split(" m (")[0].split(", ")
            got = [float(a.removeprefix(names[0] + " ")), float(b.removeprefix(names[1] + " "))]
        except ValueError:
            got = None
        tol = 1.0 / page.js("view.k") + 0.05 + 1e-6
        check(got is not None and want is not None and all(abs(g - w) <= tol for g, w in zip(got, want)),
              f"the cursor at waypoint {k} reads {text!r}: its point {want} ({names[0]}, {names[1]}) within {tol:.2f} m")
        check(frame["what"] in text, f"and names the frame ({frame['what']})")
        # Profile → map: hovering the profile near its right end picks an ascent waypoint.
        pr = page.js("(() => { const b = document.getElementById('profile').getBoundingClientRect();"
                     " return [b.left, b.top, b.width, b.height]; })()")
        page.mouse("mouseMoved", pr[0] + pr[2] - 40, pr[1] + pr[3] / 2)
        page.pump(0.3)
        ro2 = page.js("Object.assign({}, document.getElementById('readout').dataset)")
        check(ro2.get("leg") == "ascent", f"hovering the profile's end selects an ascent waypoint: {ro2}")

        shot_data = page.call("Page.captureScreenshot", format="png")["data"]
        import base64
        os.makedirs(os.path.dirname(os.path.abspath(shot)), exist_ok=True)
        with open(shot, "wb") as f:
            f.write(base64.b64decode(shot_data))
        print(f"screenshot: {shot}")

        # Console errors, exceptions, failed or outside requests, over the whole visit.
        page.pump(0.3)
        errors = []
        for e in page.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                errors.append("exception: " + json.dumps(p.get("exceptionDetails", {}))[:300])
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                errors.append("console error: " + json.dumps(p.get("args", []))[:300])
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                errors.append("log error: " + p["entry"].get("text", "")[:300])
            elif m == "Network.loadingFailed":
                errors.append("failed request: " + json.dumps(p)[:300])
            elif m == "Network.requestWillBeSent":
                u = p.get("request", {}).get("url", "")
                if not (u == url or u.startswith("data:")):
                    errors.append("request outside the file: " + u)
        check(not errors, "no console error, exception, failed or outside request"
              + ("".join("\n     " + e for e in errors)))
        ws.close()
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)
    print(f"browser: {checks - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
