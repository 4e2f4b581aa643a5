#!/usr/bin/env python3
"""`densereward report` end to end, checked in headless Chromium from file://.

Generates one episode of every mode, evaluates two scorers, writes the report, then opens it in
Chromium through Selenium: no console errors, the mode filter shows only that mode, the detail
view's video decodes (readyState >= 2), keyboard opening and Esc closing work, the collision
episode's curve marks the collision, and a screenshot is not blank. Bad inputs are refused before
anything is written.

Usage: report_test.py DENSEREWARD_BINARY CONFIG WORK_DIR
"""
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

from PIL import Image
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.common.keys import Keys
from selenium.webdriver.support.ui import Select, WebDriverWait

cli, config, work = sys.argv[1], sys.argv[2], sys.argv[3]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)


def run(*args, expect=0):
    p = subprocess.run([cli, *args], capture_output=True, text=True)
    if p.returncode != expect:
        sys.exit(f"{' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stdout}\n{p.stderr}")
    return p.stdout + p.stderr


ds = os.path.join(work, "ds")
run("generate", config, "--episodes-per-mode", "1", "--seed", "3", "--out", ds)
run("eval", ds, "--scorer", "oracle", "--out", os.path.join(work, "eval_oracle"))
run("eval", ds, "--scorer", "time_linear", "--out", os.path.join(work, "eval_time_linear"))
rep = os.path.join(work, "report")
out = run("report", ds, "--eval", os.path.join(work, "eval_oracle"), "--eval", os.path.join(work, "eval_time_linear"),
          "--out", rep, "--page-size", "4")
assert "6 episodes, 6 videos" in out, out

# Bad inputs: each refused with the file named, and the report already written stays intact.
before = open(os.path.join(rep, "index.html")).read()
os.makedirs(os.path.join(work, "not_eval"))
err = run("report", ds, "--eval", os.path.join(work, "not_eval"), "--out", rep, expect=2)
assert "not_eval/eval.json' not found" in err, err
bad = os.path.join(work, "bad_eval")
os.makedirs(bad)
with open(os.path.join(bad, "eval.json"), "w") as f:
    f.write('{"scorer": "x", "mae": {}, "episodes": [ {"episode": 0, "mae": 0.1')
err = run("report", ds, "--eval", bad, "--out", rep, expect=2)
assert "bad_eval/eval.json' is not valid JSON" in err, err
other = os.path.join(work, "other_eval")
os.makedirs(other)
ev = json.load(open(os.path.join(work, "eval_oracle", "eval.json")))
ev["episodes"][0]["episode"] = 999
json.dump(ev, open(os.path.join(other, "eval.json"), "w"))
err = run("report", ds, "--eval", other, "--out", rep, expect=2)
assert "scores episode 999, which dataset" in err, err
err = run("report", work, "--out", os.path.join(work, "nowhere"), expect=2)
assert "is not a DenseReward dataset" in err, err
assert not os.path.exists(os.path.join(work, "nowhere")), "a refused report must not create its directory"
assert open(os.path.join(rep, "index.html")).read() == before, "a refused report changed the one already written"

# The collision curve marks the collision as a fault, at the frame the dataset says.
data = open(os.path.join(rep, "data", "report.js")).read()
report = json.loads(data[data.index("=") + 1:].rstrip().rstrip(";"))
coll = [e for e in report["episodes"] if e["mode"] == "collision"][0]
assert coll["fault"] and coll["fault"]["type"] == "collision", coll
svg = open(os.path.join(rep, "curves", f"demo_{coll['i']}.svg")).read()
assert "collision (fault)" in svg and f"collision at frame {coll['fault']['frame']}" in svg
for phase, start in coll["phases"]:
    assert f"<title>phase {phase}, frames {start}-" in svg, f"phase {phase} has no named band in the collision curve"
assert ">reach</text>" in svg, "the first phase's band is not labelled"

# ---- the browser ----
opts = webdriver.ChromeOptions()
for a in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
          "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
          "--window-size=1280,1000"):
    opts.add_argument(a)
profile = tempfile.mkdtemp(prefix="chromium-profile-")
opts.add_argument("--user-data-dir=" + profile)
opts.binary_location = "/usr/bin/chromium"
opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
try:
    driver.get("file://" + os.path.abspath(os.path.join(rep, "index.html")))
    wait = WebDriverWait(driver, 20)
    wait.until(lambda d: d.find_elements(By.CSS_SELECTOR, "#cards article"))
    cards = driver.find_elements(By.CSS_SELECTOR, "#cards article")
    assert len(cards) == 4, f"page size 4, {len(cards)} cards"
    # Paging: the second page holds the other two.
    driver.find_element(By.CSS_SELECTOR, "#gallery-pager button[aria-label='next page']").click()
    assert len(driver.find_elements(By.CSS_SELECTOR, "#cards article")) == 2
    # Filter by mode: only that mode's episodes.
    Select(driver.find_element(By.ID, "f-mode")).select_by_value("collision")
    cards = driver.find_elements(By.CSS_SELECTOR, "#cards article")
    modes = {c.get_attribute("data-mode") for c in cards}
    assert cards and modes == {"collision"}, modes
    assert "1 of 6 episodes" in driver.find_element(By.ID, "gallery-count").text
    # Every gallery video has a source the browser can decode.
    Select(driver.find_element(By.ID, "f-mode")).select_by_value("")
    wait.until(lambda d: all(v.get_property("readyState") >= 1 for v in d.find_elements(By.CSS_SELECTOR, "#cards video")))
    # Keyboard: focus the collision card's Details button, open with Enter, the video decodes.
    Select(driver.find_element(By.ID, "f-mode")).select_by_value("collision")
    button = driver.find_element(By.CSS_SELECTOR, "#cards article button.open")
    driver.execute_script("arguments[0].focus()", button)
    button.send_keys(Keys.ENTER)
    wait.until(lambda d: d.find_element(By.ID, "detail").is_displayed())
    assert driver.switch_to.active_element.get_attribute("id") == "detail-h", "focus did not move to the detail view"
    video = driver.find_element(By.ID, "detail-video")
    wait.until(lambda d: video.get_property("readyState") >= 2)
    assert video.get_property("videoWidth") > 0
    assert video.get_property("error") is None
    rows = [r.text for r in driver.find_elements(By.CSS_SELECTOR, "#detail table.events tr.fault")]
    assert rows and rows[0].startswith("collision (fault)"), rows
    assert len(driver.find_elements(By.CSS_SELECTOR, "#detail .scorers figure")) == 2
    # Jump to the collision: the video seeks there.
    driver.find_element(By.CSS_SELECTOR, "#detail table.events tr.fault button").click()
    fps = report["fps"]
    wait.until(lambda d: abs(video.get_property("currentTime") - (coll["fault"]["frame"] + 0.5) / fps) < 0.2)
    time.sleep(0.5)
    png = driver.get_screenshot_as_png()
    open(os.path.join(work, "detail.png"), "wb").write(png)
    img = Image.open(io.BytesIO(png)).convert("L")
    lo, hi = img.getextrema()
    colours = len(img.getcolors(1 << 16) or [])
    assert hi - lo > 100 and colours > 20, f"screenshot looks blank: range {lo}..{hi}, {colours} grey levels"
    ActionClose = driver.switch_to.active_element
    ActionClose.send_keys(Keys.ESCAPE)
    wait.until(lambda d: not d.find_element(By.ID, "detail").is_displayed())
    assert driver.switch_to.active_element.get_attribute("data-index") == str(coll["i"]), "focus did not return"
    # The evaluation section: worst first for time_linear.
    Select(driver.find_element(By.ID, "worst-scorer")).select_by_value("time_linear")
    maes = [float(r.find_elements(By.TAG_NAME, "td")[4].text) for r in driver.find_elements(By.CSS_SELECTOR, "#worst tbody tr")]
    assert maes and maes == sorted(maes, reverse=True), maes
    # A deep link opens its episode.
    driver.get("file://" + os.path.abspath(os.path.join(rep, "index.html")) + f"#episode={coll['i']}")
    wait.until(lambda d: d.find_element(By.ID, "detail").is_displayed())
    driver.save_screenshot(os.path.join(work, "overview.png"))
    errors = [e for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert not errors, errors
finally:
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)
print("report: ok")
