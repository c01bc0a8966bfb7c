"""Headless Chromium for the tests that look at a page as a reader sees it, with no network: a
page that needs the internet to show its maths fails here as it would on an offline machine."""

from __future__ import annotations

import shutil

import pytest

#: What keeps the browser off the network: every host name unresolvable, and a proxy that does
#: not exist (``file://`` pages and their files load; nothing else does).
OFFLINE = ("--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=http://127.0.0.1:9", "--proxy-bypass-list=<-loopback>")


def chromium(width: int = 1200, height: int = 1000):
    """A headless Chromium with no network (a skip where it or selenium is not installed)."""
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
    from selenium.webdriver.chrome.service import Service

    binary = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not binary or not driver:
        pytest.skip("headless Chromium is not installed (Debian: chromium, chromium-driver)")
    options = webdriver.ChromeOptions()
    options.binary_location = binary
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", f"--window-size={width},{height}",
                "--allow-file-access-from-files", *OFFLINE):
        options.add_argument(arg)
    return webdriver.Chrome(service=Service(driver), options=options)
