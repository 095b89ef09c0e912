"""The quarter car that the forced-response and sliding-mode peers share (frc_rom.py,
frc_folds.py, slide_modes.py): body M, wheel m, tyre KT, the cubic spring K1 U + K3 U^3 of the
design notes' Table 2, written out as a model file here with the peer's own [damper] section,
so that each peer's closed form and the file jounce reads take their numbers from one place;
and the half-sine bump the road peers drive a quarter car over (road_bump.py, laws_quarter.py)."""
import numpy as np

M, m, KT, K1, K3 = 592.25, 108.5, 258000.0, 55000.0, 5.5e6


def ini(damper):
    """The model file's text; damper: the [damper] section's lines, e.g. "law = linear\\nc = 2000"."""
    return f"""[model]
type = quarter-car
[body]
mass = {M!r}
[wheel]
mass = {m!r}
[tyre]
stiffness = {KT:.0f}
[spring]
law = cubic
k1 = {K1:.0f}
k3 = {K3 / 1e6:g}e6
[damper]
{damper}
"""


LINEAR = ini("law = linear\nc = 2000")  # the linear damper 2000 V of the frc peers


def half_sine(H, L, X, V):
    """The road under the wheel of `half-sine:height=H,length=L,at=X` driven over at speed V:
    a function of time giving the height and its rate, zero off the bump."""
    def road(t):
        s = V * t
        if X <= s <= X + L:
            ph = np.pi * (s - X) / L
            return H * np.sin(ph), H * np.pi * V / L * np.cos(ph)
        return 0.0, 0.0
    return road
