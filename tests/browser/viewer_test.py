"""Drives graspd's /viewer in headless Chromium against a running server.

Plans the shipped example and checks that grasps are listed, that the canvas is not blank (its
pixels), that a grasp can be selected and a rejection reason toggled (the drawing changes), that
the friction column and the timings chart are filled and the JSON download holds the plan; then
that a functional task draws its overlays and /register answers, that a server error is shown as
the server words it, and that an empty result is handled. Saves a screenshot of the example.
Fails on any console error or uncaught page error, except the browser's own log line for the one
request that is meant to fail.
"""

import argparse
import base64
import json
import sys
import urllib.error
import urllib.request

from playwright.sync_api import sync_playwright

PLAN_TIMEOUT_MS = 240_000

# Counts the canvas pixels that differ from the background (the renderer's clear colour), and
# returns a digest of the frame to tell two drawings apart.
CANVAS_PIXELS = """() => {
  const canvas = document.getElementById('canvas');
  const copy = document.createElement('canvas');
  copy.width = canvas.width;
  copy.height = canvas.height;
  const ctx = copy.getContext('2d');
  ctx.drawImage(canvas, 0, 0);
  const data = ctx.getImageData(0, 0, copy.width, copy.height).data;
  const background = [0.09, 0.1, 0.12].map((c) => Math.round(c * 255));
  let drawn = 0;
  let digest = 0;
  for (let i = 0; i < data.length; i += 4) {
    const d = Math.abs(data[i] - background[0]) + Math.abs(data[i + 1] - background[1]) +
      Math.abs(data[i + 2] - background[2]);
    if (d > 24) drawn++;
    digest = (digest * 31 + data[i] + 7 * data[i + 1] + 13 * data[i + 2]) >>> 0;
  }
  return { drawn, total: data.length / 4, digest };
}"""


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def wait_idle(page, timeout=PLAN_TIMEOUT_MS):
    page.wait_for_selector('body[data-state="idle"]', timeout=timeout)


def error_text(page):
    box = page.locator("#error")
    return box.text_content() if box.is_visible() else ""


def expect_no_error(page, step):
    text = error_text(page)
    check(not text, f"{step}: the page shows an error: {text}")


def grasp_rows(page):
    return page.locator("#grasp-list tr.grasp-row")


def server_error(url, body):
    """The error message the server gives for a /plan body, as it words it."""
    request = urllib.request.Request(
        f"{url}/plan",
        data=json.dumps(body).encode(),
        headers={"content-type": "application/json"},
    )
    try:
        urllib.request.urlopen(request, timeout=60)
    except urllib.error.HTTPError as e:
        return e.code, json.load(e)["error"]
    raise Failure("the broken cloud was accepted by the server")


def plan(page, step):
    page.click("#plan")
    wait_idle(page)
    expect_no_error(page, step)


def run(args):
    console_errors = []
    allowed = []  # substrings of console errors a step expects

    def on_console(message):
        if message.type != "error":
            return
        if any(a in message.text for a in allowed):
            return
        console_errors.append(f"console.error: {message.text} ({message.location})")

    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=args.chromium,
            headless=True,
            # No GPU here: WebGL2 on SwiftShader, Chromium's software renderer.
            args=["--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
        )
        page = browser.new_page(viewport={"width": 1400, "height": 900}, accept_downloads=True)
        page.on("console", on_console)
        page.on("pageerror", lambda e: console_errors.append(f"page error: {e}"))

        page.goto(f"{args.url}/viewer")
        wait_idle(page, 30_000)
        expect_no_error(page, "opening /viewer")

        # The shipped example, planned as the page is set up.
        page.select_option("#example", "scene")
        page.click("#load-example")
        wait_idle(page)
        expect_no_error(page, "loading the example")
        info = page.text_content("#cloud-info")
        check("30000 points drawn" in info, f"example not drawn: {info}")
        page.select_option("#planner", args.planner)
        plan(page, "planning the example")
        rows = grasp_rows(page).count()
        check(rows > 0, f"no grasps listed: {page.text_content('#grasp-summary')}")
        print(f"example: {rows} grasps; {page.text_content('#status')}")

        pixels = page.evaluate(CANVAS_PIXELS)
        check(
            pixels["drawn"] > 0.02 * pixels["total"],
            f"canvas looks blank: {pixels['drawn']} of {pixels['total']} pixels drawn",
        )
        print(f"canvas: {pixels['drawn']} of {pixels['total']} pixels drawn")

        friction = [
            grasp_rows(page).nth(i).locator("td").nth(3).text_content() for i in range(rows)
        ]
        check(any(f != "–" for f in friction), f"no friction from /evaluate: {friction}")
        check(page.locator("#timings .bar-row").count() > 0, "no stage timings drawn")

        # Select another grasp: the list and the 3-D highlight follow.
        pick = 1 if rows > 1 else 0
        grasp_rows(page).nth(pick).click()
        check(
            "selected" in (grasp_rows(page).nth(pick).get_attribute("class") or ""),
            "the clicked grasp is not selected",
        )
        check(
            f"selected #{pick + 1}" in page.text_content("#grasp-summary"),
            page.text_content("#grasp-summary"),
        )
        before = page.evaluate(CANVAS_PIXELS)

        # Show the candidates of one rejection reason.
        toggles = page.locator("#rejections input[data-reason]:not([disabled])")
        check(toggles.count() > 0, f"no rejection reason to toggle: {page.text_content('#rejections')}")
        reason = toggles.first.get_attribute("data-reason")
        toggles.first.check()
        page.wait_for_timeout(300)
        after = page.evaluate(CANVAS_PIXELS)
        check(
            before["digest"] != after["digest"],
            f"showing the {reason} candidates changed nothing on the canvas",
        )
        print(f"toggled rejection reason {reason}")

        with page.expect_download() as download:
            page.click("#download")
        record = json.loads(open(download.value.path(), encoding="utf-8").read())
        check(
            len(record["plan"]["response"]["grasps"]) == rows
            and "ply_b64" in record["plan"]["request"]["cloud"]
            and record["evaluate"]["response"]["verdicts"],
            "the download lacks the plan or the evaluation",
        )
        page.screenshot(path=args.screenshot)
        print(f"screenshot: {args.screenshot}")

        # A functional task: overlays and /register.
        page.select_option("#example", "door_handle")
        page.click("#load-example")
        wait_idle(page)
        check(page.input_value("#task") == "door_handle", "the task did not follow the example")
        plan(page, "planning the door handle")
        task_info = page.inner_text("#task-info")
        check("task frame" in task_info, f"no task summary: {task_info}")
        page.click("#register")
        wait_idle(page)
        expect_no_error(page, "registering the door handle")
        check("/register" in page.text_content("#task-info"), page.text_content("#task-info"))
        print(f"door handle: {grasp_rows(page).count()} grasps; {' | '.join(task_info.split(chr(10)))}")

        # A file the server refuses: its words in the page.
        broken = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"
        page.select_option("#task", "pick")
        page.set_input_files(
            "#file", files=[{"name": "broken.ply", "mimeType": "application/octet-stream", "buffer": broken}]
        )
        page.wait_for_function("document.getElementById('cloud-info').textContent.includes('broken.ply')")
        wait_idle(page)
        status, error = server_error(
            args.url,
            {
                "cloud": {"ply_b64": base64.b64encode(broken).decode()},
                "task": {"kind": "pick"},
                "planner": args.planner,
                "max_grasps": 10,
                "return_rejected": True,
            },
        )
        allowed.append(f"the server responded with a status of {status}")
        page.click("#plan")
        wait_idle(page)
        allowed.pop()
        shown = error_text(page)
        check(
            error["message"] in shown and error["code"] in shown,
            f"the server said {error}, the page shows {shown!r}",
        )
        check(grasp_rows(page).count() == 0, "grasps listed after a failed plan")
        print(f"server error shown: {shown}")

        # A valid cloud with nothing to grasp: an empty result, no crash.
        one_point = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0.5\n"
        page.set_input_files(
            "#file", files=[{"name": "one_point.ply", "mimeType": "application/octet-stream", "buffer": one_point}]
        )
        page.wait_for_function("document.getElementById('cloud-info').textContent.includes('one_point.ply')")
        wait_idle(page)
        plan(page, "planning one point")
        summary = page.text_content("#grasp-summary")
        check(grasp_rows(page).count() == 0 and "no grasp returned" in summary, summary)
        print(f"empty result: {summary}")

        browser.close()

    if console_errors:
        raise Failure("errors in the page:\n  " + "\n  ".join(console_errors))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--url", required=True, help="graspd's REST base URL")
    parser.add_argument("--chromium", required=True, help="the Chromium binary")
    parser.add_argument("--screenshot", required=True, help="where to save the screenshot")
    parser.add_argument("--planner", default="network", choices=["network", "geometric"])
    args = parser.parse_args()
    args.url = args.url.rstrip("/")
    try:
        run(args)
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print("viewer browser test: OK")


if __name__ == "__main__":
    main()
