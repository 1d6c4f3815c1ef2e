"""Writes docs/img/studio.png (a screenshot) and docs/img/studio.gif (a short recording) of
the studio, taken by the browser test's headless Chromium: the PERA-3 circle (20 s) opened,
then alpha_1's slider moved twice and the run played back.

    PYTHONPATH=src python tests/studio/make_studio_media.py
"""

import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _studio_browser import (  # noqa: E402
    browser,
    click_button,
    dismiss_notices,
    finished,
    run_number,
    slider_track,
    wait,
)

ROOT = Path(__file__).resolve().parents[2]
PNG, GIF = ROOT / "docs" / "img" / "studio.png", ROOT / "docs" / "img" / "studio.gif"
SIZE = (1600, 1000)


def main() -> None:
    import io

    from PIL import Image
    from selenium.webdriver.common.action_chains import ActionChains

    from armctl.studio import studio

    app = studio("pera3-circle-sim", open_browser=False, block=False,
                 folder=tempfile.mkdtemp(), say=lambda s: None)  # fmt: skip
    frames = []
    try:
        with browser(*SIZE) as d:
            d.get(app.url)
            wait("the first run", lambda: finished(d), timeout=600)
            time.sleep(1.0)
            dismiss_notices(d)

            def grab():
                img = Image.open(io.BytesIO(d.get_screenshot_as_png())).convert("RGB")
                frames.append(img.resize((SIZE[0] * 2 // 5, SIZE[1] * 2 // 5)))

            grab()
            track = slider_track(d, "alpha_1 (log10)")
            for x in (-0.35, 0.1):
                n = run_number(d)
                ActionChains(d).move_to_element_with_offset(track, int(x * track.size["width"]), 0).click().perform()  # fmt: skip
                for _ in range(4):
                    grab()
                wait("the run", lambda n=n: finished(d, n), timeout=120)
                time.sleep(0.5)
                grab()
            click_button(d, "Play / pause")
            for _ in range(24):
                time.sleep(0.25)
                grab()
            d.save_screenshot(str(PNG))
    finally:
        app.close()
    frames[0].save(GIF, save_all=True, append_images=frames[1:], duration=250, loop=0,
                   optimize=True)  # fmt: skip
    print(f"wrote {PNG} and {GIF} ({len(frames)} frames)")


if __name__ == "__main__":
    main()
