"""The published Ch. 5 setup: the on-board controller of Eq. (5.7) and the box scene of §5.3.2.

The controller Dc(z) = Kc·(z − zc)/(z − 1)² with the sign of the zero corrected (the printed
"(z + zc)" is unstable for every slope) and Kc = 0.07 read as PSI per kΩ (the reading under which
the published threshold T = 33 kΩ is "slightly above" the free-motion error; notebook 03 shows
both computations), run as p(k) = 2p(k−1) − p(k−2) + Kc·(e(k) − zc·e(k−1)) within 0–50 kPa.
The box is the 0.03 m cube of §5.3.2 under a planar constant-curvature finger whose length and
full bending are assumptions (not in the text).

The virtual lab simulates with these pieces and writes them into the dataset's setup.json;
notebook 03 draws on the controller in both unit readings for its reproduction of Eq. (5.7).

Dissertation: §5.3.1 Eq. (5.7), §5.3.2 (box and rest pose).
"""

from __future__ import annotations

from kinesthetic.control.controllers import DiscreteController
from kinesthetic.ledger import paper
from kinesthetic.sensing.static import relation
from kinesthetic.sim.plants.static_map import FingerGeometry, contact_level_for_box

__all__ = [
    "PSI_KPA",
    "H_S",
    "KC",
    "ZC",
    "P_MAX_KPA",
    "THRESHOLD_KOHM",
    "FREE",
    "GEOMETRY",
    "controller",
    "box_contact",
]

PSI_KPA = 6.894757  #: kPa per PSI
H_S = paper.value("ch5.h_s")  #: controller sample time (s)
KC = paper.value("ch5.Kc")  #: printed gain (read as PSI/kΩ)
ZC = paper.value("ch5.zc")  #: controller zero, used as (z − zc)
P_MAX_KPA = paper.value("ch5.p_max_kpa")
THRESHOLD_KOHM = paper.value("ch5.threshold_kohm")
#: free relation Eq. (5.2), ΔR in kΩ of p in kPa
FREE = relation(paper.value("ch5.curv_free"), source="Eq. (5.2)")
GEOMETRY = FingerGeometry()  #: 0.08 m finger bending 135° at 50 kPa (assumptions), §5.3.2 rest pose


def controller(reading: str = "psi", antiwindup: bool = True) -> DiscreteController:
    """Dc(z) = Kc·(z − zc)/(z − 1)² as p(k) = 2p(k−1) − p(k−2) + Kc(e(k) − zc e(k−1)), 0–50 kPa.

    Args:
        reading: ``"psi"`` — Kc in PSI/kΩ (gain in kPa/kΩ = 0.07·6.894757); ``"kpa"`` — Kc in kPa/kΩ.
        antiwindup: conditional integration (the clamped command enters the history).

    Dissertation: §5.3.1 Eq. (5.7) (sign of the zero corrected).
    """
    if reading not in ("psi", "kpa"):
        raise ValueError(f"controller(reading={reading!r}): expected 'psi' or 'kpa'")
    return DiscreteController.double_integrator(
        KC,
        ZC,
        H_S,
        u_min=0.0,
        u_max=P_MAX_KPA,
        gain_scale=PSI_KPA if reading == "psi" else 1.0,
        antiwindup=antiwindup,
        current_error=True,
    )


def box_contact() -> dict:
    """The bending level (kΩ) at which the finger meets the box of §5.3.2 (see contact_level_for_box).

    Dissertation: §5.3.2 (0.03 m cube, tip 0.0174 m from its front edge).
    """
    return contact_level_for_box(
        GEOMETRY,
        FREE(P_MAX_KPA),
        box_side_m=paper.value("ch5.box_side_m"),
        tip_to_edge_m=paper.value("ch5.tip_to_edge_m"),
    )
