#!/usr/bin/env python3
"""How long `densereward report` takes on a large dataset, and how long Chromium takes to show it.

A large dataset is made from a small generated one by repeating its episodes under new indices
(labels, events and previews kept; camera frames left out, since the report never reads them),
so the figure measures the report writer and the page, not the simulator.

Usage: report_bench.py DENSEREWARD_BINARY SMALL_DATASET WORK_DIR [EPISODES=10000]
Prints a Markdown table.
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time

import h5py

cli, small, work = sys.argv[1], sys.argv[2], sys.argv[3]
episodes = int(sys.argv[4]) if len(sys.argv) > 4 else 10000
big = os.path.join(work, "big")
shutil.rmtree(work, ignore_errors=True)
os.makedirs(os.path.join(big, "previews"))
for name in ("config.yaml", "stats.json"):
    if os.path.exists(os.path.join(small, name)):
        shutil.copy(os.path.join(small, name), big)

t0 = time.time()
sources = []
for shard in sorted(f for f in os.listdir(small) if f.endswith(".hdf5")):
    with h5py.File(os.path.join(small, shard)) as f:
        for name in f["data"]:
            sources.append((os.path.join(small, shard), name))
per_shard = 500
for start in range(0, episodes, per_shard):
    with h5py.File(os.path.join(big, f"data_{start // per_shard:03d}.hdf5"), "w") as out:
        data = out.create_group("data")
        handles = {}
        for i in range(start, min(start + per_shard, episodes)):
            path, name = sources[i % len(sources)]
            src = handles.setdefault(path, h5py.File(path))["data"][name]
            g = data.create_group(f"demo_{i}")
            for k, v in src.attrs.items():
                g.attrs[k] = v
            for k in src:
                if k != "obs":
                    src.copy(k, g)
            obs = g.create_group("obs")
            for k in src["obs"]:
                if not k.endswith("_image"):
                    src["obs"].copy(k, obs)
            preview = os.path.join(small, "previews", name + ".mp4")
            if os.path.exists(preview):
                os.link(preview, os.path.join(big, "previews", f"demo_{i}.mp4"))
        for h in handles.values():
            h.close()
make_s = time.time() - t0

t0 = time.time()
subprocess.run([cli, "report", big, "--out", os.path.join(work, "report")], check=True, stdout=subprocess.DEVNULL)
report_s = time.time() - t0

from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

opts = webdriver.ChromeOptions()
for a in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
          "--disable-component-update", "--disable-sync", "--no-first-run"):
    opts.add_argument(a)
profile = tempfile.mkdtemp()
opts.add_argument("--user-data-dir=" + profile)
opts.binary_location = "/usr/bin/chromium"
driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
try:
    t0 = time.time()
    driver.get("file://" + os.path.abspath(os.path.join(work, "report", "index.html")))
    WebDriverWait(driver, 120).until(lambda d: d.find_elements(By.CSS_SELECTOR, "#cards article"))
    load_s = time.time() - t0
    t0 = time.time()
    Select(driver.find_element(By.ID, "f-mode")).select_by_value("collision")
    WebDriverWait(driver, 60).until(lambda d: {c.get_attribute("data-mode") for c in d.find_elements(By.CSS_SELECTOR, "#cards article")} == {"collision"})
    filter_s = time.time() - t0
finally:
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)
# Videos are hard links to the dataset's previews: count only what the report adds.
size = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(os.path.join(work, "report")) for f in fs
           if os.stat(os.path.join(dp, f)).st_nlink == 1)
print(f"| episodes | make dataset (s) | `densereward report` (s) | report size without the linked videos (MB) | page load to first cards (s) | filter by mode (s) |")
print(f"|---|---|---|---|---|---|")
print(f"| {episodes} | {make_s:.1f} | {report_s:.2f} | {size / 1e6:.1f} | {load_s:.2f} | {filter_s:.2f} |")
