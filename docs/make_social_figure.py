"""Draw docs/images/social_layer_profile.png: the social layer's cost against distance per mood.

    PYTHONPATH=$PWD python docs/make_social_figure.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cogarch.tier4_skills.navigation.social_layer import SocialLayer  # noqa: E402

OUT = Path(__file__).resolve().parent / "images" / "social_layer_profile.png"


def main() -> None:
    layer = SocialLayer()
    d = np.linspace(0.0, 2.6, 1000)
    figure, (profile, walker) = plt.subplots(1, 2, figsize=(11, 4.2))
    colours = {"positive": "tab:green", "neutral": "tab:orange", "negative": "tab:red"}
    for mood, colour in colours.items():
        cost = layer.cost_at_distance(d, mood).astype(float)
        profile.plot(d, cost, color=colour, label=f"{mood} (r = {layer.radius(mood):g} m)")
        profile.axvline(layer.radius(mood), color=colour, ls="--", lw=0.8)
    profile.axhline(layer.radius_cost, color="grey", lw=0.8, ls=":")
    profile.text(2.05, layer.radius_cost + 4, f"cost at r = {layer.radius_cost:g}", fontsize=8)
    profile.text(1.9, 90, f"written out to r + {layer.edge_margin:g} m", fontsize=8)
    profile.set_xlabel("distance from the person's centre (m)")
    profile.set_ylabel("cost written")
    profile.set_ylim(0, 256)
    profile.set_title("still person: one Gaussian, covariance by mood\n(body 254; in a costmap "
                      "the robot's inscribed radius round it is 253)", fontsize=10)
    profile.legend(fontsize=8)
    res = 0.05
    offsets = np.arange(-72, 73) * res
    grid = layer.cost_at(offsets[None, :], offsets[:, None], "negative", 0.5, 0.0)
    image = walker.imshow(np.ma.masked_equal(grid.astype(float), 0), origin="lower",
                          extent=(offsets[0], offsets[-1], offsets[0], offsets[-1]),
                          cmap="viridis", vmin=0, vmax=254)
    walker.add_patch(plt.Circle((0, 0), layer.radius("negative"), fill=False, color="r", ls="--"))
    walker.arrow(0, 0, 0.8, 0, head_width=0.12, color="w")
    walker.set_title("negative person walking at 0.5 m/s (+x): the front stretches\n"
                     "(variance x (1 + 5 v)); dashed: the still 1.6 m radius", fontsize=10)
    walker.set_xlabel("x (m)")
    walker.set_ylabel("y (m)")
    figure.colorbar(image, ax=walker, label="cost")
    figure.tight_layout()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
