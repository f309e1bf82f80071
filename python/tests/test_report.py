"""`vdamp check --report` in a real headless browser: Chromium (Debian's package, which tests/all.sh installs)
opens each report through the DevTools protocol; the page must load without a console message of level
error, show its verdict, fit one A4 page when printed, and leave a screenshot in target/report-screenshots for
review."""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import websocket  # websocket-client

from conftest import ROOT

SCREENSHOTS = ROOT / "target" / "report-screenshots"

CASES = [
    ("fixtures/logs/intact.csv", "PASS", "pass", ()),
    ("fixtures/logs/front_degraded.csv", "FAIL", "fail", ()),
    ("fixtures/bad/too_fast.csv", "NO VERDICT", "refused", ()),
    ("fixtures/faults/rear_degraded.twice.csv", "FAIL", "fail", ()),
    # The longest page: a warning, the damping estimate and a named corner with its partner.
    ("fixtures/faults/rear_degraded.twice.csv", "FAIL", "fail", ("--limits", "builtin:service")),
]


def chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    raise RuntimeError("no Chromium: tests/all.sh installs Debian's `chromium` package")


class Browser:
    """One headless Chromium with a page, driven over the DevTools protocol."""

    def __init__(self, profile: Path) -> None:
        self.process = subprocess.Popen(
            [
                chromium(),
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-background-networking",
                "--no-first-run",
                f"--user-data-dir={profile}",
                "--remote-debugging-port=0",
                "--remote-allow-origins=*",
                "--window-size=800,1130",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        port_file = profile / "DevToolsActivePort"
        deadline = time.monotonic() + 30
        while not port_file.exists() or not port_file.read_text().strip():
            if time.monotonic() > deadline or self.process.poll() is not None:
                raise RuntimeError("Chromium did not start")
            time.sleep(0.1)
        port = int(port_file.read_text().split()[0])
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=10) as answer:
            pages = [t for t in json.load(answer) if t["type"] == "page"]
        self.socket = websocket.create_connection(pages[0]["webSocketDebuggerUrl"], timeout=30)
        self.next_id = 0
        self.events: list[dict[str, Any]] = []
        for domain in ("Page", "Runtime", "Log"):
            self.call(f"{domain}.enable")

    def call(self, method: str, **params: Any) -> dict[str, Any]:
        self.next_id += 1
        self.socket.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            message = json.loads(self.socket.recv())
            if message.get("id") == self.next_id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return dict(message.get("result", {}))
            self.events.append(message)

    def open(self, url: str) -> None:
        self.events.clear()
        self.call("Page.navigate", url=url)
        deadline = time.monotonic() + 30
        while not any(e.get("method") == "Page.loadEventFired" for e in self.events):
            if time.monotonic() > deadline:
                raise RuntimeError(f"{url} did not load")
            self.events.append(json.loads(self.socket.recv()))

    def errors(self) -> list[str]:
        """Console messages of level error, exceptions, failed loads since the page was opened."""
        found = []
        for e in self.events:
            method, params = e.get("method"), e.get("params", {})
            if method == "Runtime.exceptionThrown":
                found.append(str(params["exceptionDetails"]))
            elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                found.append(str(params.get("args")))
            elif method == "Log.entryAdded" and params["entry"]["level"] == "error":
                found.append(params["entry"]["text"])
        return found

    def evaluate(self, expression: str) -> Any:
        return self.call("Runtime.evaluate", expression=expression, returnByValue=True)["result"].get("value")

    def close(self) -> None:
        self.socket.close()
        self.process.terminate()
        self.process.wait(timeout=10)


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    profile = Path(tempfile.mkdtemp(prefix="vdamp-chromium-"))
    b = Browser(profile)
    try:
        yield b
    finally:
        b.close()
        shutil.rmtree(profile, ignore_errors=True)


@pytest.mark.parametrize(("log", "headline", "state", "options"), CASES)
def test_the_report_shows_its_verdict_in_a_browser(
    cli: Path, browser: Browser, tmp_path: Path, log: str, headline: str, state: str, options: tuple[str, ...]
) -> None:
    page = tmp_path / "report.html"
    command = [str(cli), "check", "--quiet", log, *options, "--report", str(page)]
    run = subprocess.run(command, capture_output=True, text=True)
    assert run.returncode in (0, 1, 2), run.stderr
    html = page.read_text()
    assert "<script" not in html and "http://" not in html.replace('xmlns="http://www.w3.org/2000/svg"', "")
    browser.open(page.as_uri())
    assert browser.errors() == []
    shown = browser.evaluate(
        """(() => {
            const v = document.getElementById('verdict');
            const box = v.getBoundingClientRect();
            const style = getComputedStyle(v);
            return {text: v.innerText, classes: v.className, width: box.width, height: box.height, top: box.top,
                    visible: style.visibility === 'visible' && style.display !== 'none' && style.opacity === '1'};
        })()"""
    )
    assert shown["visible"] and shown["width"] > 300 and shown["height"] > 40 and 0 <= shown["top"] < 200, shown
    assert shown["text"].splitlines()[0].strip() == headline, shown
    assert state in shown["classes"].split()
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    shot = browser.call("Page.captureScreenshot", format="png", captureBeyondViewport=True)
    name = Path(log).stem + ("-service" if options else "")
    (SCREENSHOTS / f"{name}.png").write_bytes(base64.b64decode(shot["data"]))
    pdf = base64.b64decode(browser.call("Page.printToPDF", preferCSSPageSize=True, printBackground=True)["data"])
    (SCREENSHOTS / f"{name}.pdf").write_bytes(pdf)
    pages = len(re.findall(rb"/Type\s*/Page[^s]", pdf))
    assert pages == 1, f"{log}: the printed report has {pages} pages"


def test_to_html_is_the_cli_report(cli: Path, tmp_path: Path) -> None:
    import vdamp

    for log, _, _, options in CASES:
        page = tmp_path / "cli.html"
        subprocess.run([str(cli), "check", "--quiet", log, *options, "--report", str(page)], check=False)
        limits = options[1] if options else None
        assert vdamp.check(log, limits=limits).to_html() == page.read_text(), log


def test_a_streamed_result_has_its_report() -> None:
    import vdamp

    sim = vdamp.simulate(condition="rear_degraded", speed_kmh=8.0, seed=3)
    evaluator = vdamp.Evaluator(wheelbase_m=2.791)
    results = [evaluator.push(*s) for s in zip(sim.t, sim.ax, sim.ay, sim.az, sim.wx, sim.wy, sim.wz)]
    streamed = next(r for r in results if r is not None)
    page = streamed.to_html()
    assert "The rear axle's dampers are worn" in page and "verdict <code>rear_degraded</code>" in page
