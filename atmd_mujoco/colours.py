"""One colour per controller, the same in the Rerun recording (its plots, its 3-D view) and every matplotlib figure.

The references are neutral and muted (greys and greyed tints, each a different lightness or hue) and, in the
figures, dashed or dotted; the controllers are saturated hues, each its own. A registered controller keeps its
colour from run to run (by its place in CONTROLLER_ORDER); another name (a variant, a user's policy) takes the next
free colour in the order the command met it. Every colour reads on Rerun's light and dark themes and on white paper
(CIE lightness between 30 and 80).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Style:
    rgb: tuple[int, int, int]
    dash: str = "-"        # matplotlib line style: "-" a controller, "--", ":", "-." a reference
    width: float = 1.2     # matplotlib line width (points); Rerun's lines are `width` pixels thick
    reference: bool = False

    @property
    def hex(self) -> str:
        return "#{:02x}{:02x}{:02x}".format(*self.rgb)

    @property
    def mpl(self) -> dict:
        """Keyword arguments of matplotlib's plot() for this series."""
        return {"color": self.hex, "ls": self.dash, "lw": self.width}


REFERENCES = {  # neutral: the uncontrolled building dark grey, the passive TMD light grey, the bounds greyed tints
    "uncontrolled": Style((85, 85, 85), "-", 1.8, True),
    "passive": Style((150, 150, 150), "--", 1.6, True),
    "bound": Style((105, 128, 165), ":", 1.8, True),         # greyed blue
    "bound-ideal": Style((170, 132, 108), "-.", 1.6, True),  # greyed brown
}

CONTROLLER_ORDER = ("lqr", "lqg", "osmc", "flc", "fopid", "osac", "at2nf", "mpc", "mpc-preview", "mpc-id",
                    "mpc-preview-id", "velocity-feedback")
PALETTE = (  # saturated, distinct hues: Tableau's (its grey and brown left out), then more; the slots of
    # CONTROLLER_ORDER first, the free colours after
    (31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (23, 190, 207),
    (227, 119, 194), (188, 189, 34), (0, 128, 128), (230, 171, 2), (0, 60, 180), (120, 200, 60),
    (200, 0, 120), (106, 61, 154), (251, 154, 153), (140, 86, 75),
)


SLOTS = {n: i for i, n in enumerate(CONTROLLER_ORDER)}  # a registered controller's colour: PALETTE[its slot]
FREE = PALETTE[len(CONTROLLER_ORDER):]                     # the others', in the order a command meets them


def style_of(name: str, order: list[str] | tuple[str, ...] = ()) -> Style:
    """The style of `name` among the runs `order` (the controllers of one command, in its order)."""
    if name in REFERENCES:
        return REFERENCES[name]
    if name in SLOTS:
        return Style(PALETTE[SLOTS[name]])
    others = [n for n in dict.fromkeys(order) if n not in REFERENCES and n not in SLOTS]
    return Style(FREE[others.index(name) % len(FREE)] if name in others else FREE[0])


def colour_of(name: str, order: list[str] | tuple[str, ...] = ()) -> tuple[int, int, int]:
    """RGB of `name` (Rerun takes it as it is)."""
    return style_of(name, order).rgb


def lightness(rgb: tuple[int, int, int]) -> float:
    """CIE L* (0 black .. 100 white) of an sRGB colour: how light it reads, whatever its hue."""
    def lin(c: float) -> float:
        c /= 255
        return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
    y = 0.2126 * lin(rgb[0]) + 0.7152 * lin(rgb[1]) + 0.0722 * lin(rgb[2])
    return 116 * y ** (1 / 3) - 16 if y > 216 / 24389 else 24389 / 27 * y


def chroma(rgb: tuple[int, int, int]) -> int:
    """How far from grey: the spread of the channels (0 a grey, 255 a pure hue)."""
    return max(rgb) - min(rgb)


def sequence(i: int) -> str:
    """The i-th colour for what is not a controller (the records of preview.py's lines), as hex: the colours no
    registered controller has first, so that a record is not read as a controller."""
    order = FREE + PALETTE[:len(CONTROLLER_ORDER)]
    return Style(order[i % len(order)]).hex


HATCHES = ("", "//", "..", "xx", "\\\\", "++", "oo", "--")  # bars of one controller, told apart by record or plant


def hatch_legend(ax, labels: list[str], **kwargs) -> None:
    """A legend of the hatches (white patches) for bars coloured by controller and hatched by record or plant."""
    from matplotlib.patches import Patch
    handles = [Patch(facecolor="white", edgecolor="k", hatch=HATCHES[j % len(HATCHES)], label=label)
               for j, label in enumerate(labels)]
    ax.legend(handles=handles, **kwargs)
