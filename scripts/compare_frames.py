#!/usr/bin/env python3
"""Puts an ideal and a paper camera frame side by side, each whole and with the droplet and ball
enlarged, into one PNG (the frames of docs/estimation.md, "The paper camera").

    scripts/compare_frames.py IDEAL.png PAPER.png OUT.png "title"

The frames come from `ferro sim SCENARIO --profile ideal|paper --snapshot T:FILE.png`.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Half the side of the enlarged square around the droplet [px] (the rig's 0.11 mm per pixel).
ZOOM_HALF_PX = 40
# The droplet is where the red channel is darker than this (0..1): ink against a lit floor.
INK = 0.35


def droplet_centre(image):
    ys, xs = np.where(image[:, :, 0] < INK)
    return int(np.median(ys)), int(np.median(xs))


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    ideal_file, paper_file, out_file, title = sys.argv[1:]
    frames = [("ideal profile", mpimg.imread(ideal_file)), ("paper profile", mpimg.imread(paper_file))]
    figure, axes = plt.subplots(2, 2, figsize=(11, 9.5), gridspec_kw={"height_ratios": [1, 1.2]})
    for column, (name, image) in enumerate(frames):
        y, x = droplet_centre(image)
        top, left = max(0, y - ZOOM_HALF_PX), max(0, x - ZOOM_HALF_PX)
        axes[0][column].imshow(image)
        axes[0][column].add_patch(plt.Rectangle((left, top), 2 * ZOOM_HALF_PX, 2 * ZOOM_HALF_PX, fill=False,
                                                edgecolor="yellow", linewidth=1))
        axes[0][column].set_title(name)
        axes[1][column].imshow(image[top:top + 2 * ZOOM_HALF_PX, left:left + 2 * ZOOM_HALF_PX], interpolation="nearest")
        axes[1][column].set_title("%s, %d x %d px around the droplet" % (name, 2 * ZOOM_HALF_PX, 2 * ZOOM_HALF_PX))
        for axis in axes[:, column]:
            axis.set_xticks([])
            axis.set_yticks([])
    figure.suptitle(title)
    figure.tight_layout()
    figure.savefig(out_file, dpi=72)


if __name__ == "__main__":
    main()
