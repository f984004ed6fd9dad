"""Analytic reference values for the tests, computed from the paper's inputs (references/paper.toml)
with rockdyn.checker.analytic. Sources: references/analytic.md."""
import math

from rockdyn.checker import analytic
from rockdyn.references import paper


def elastic(name):
    m = paper()["materials"][name]
    if "young" in m:
        mod = analytic.constrained_modulus(m["young"], m["poisson"])
        shear = m["young"] / (2 * (1 + m["poisson"]))
    else:
        mod, shear = m["bulk"] + 4 * m["shear"] / 3, m["shear"]
    rho = m["density"]
    return {"rho": rho, "cp": math.sqrt(mod / rho), "cs": math.sqrt(shear / rho),
            "zp": math.sqrt(rho * mod), "zs": math.sqrt(rho * shear)}


def table5():
    """Correct Table 5 strains (and the paper's convention) for incident strain 0.0027."""
    st, al = elastic("viscomax350"), elastic("al7075t6")
    return analytic.table5(paper()["table5"]["analytic"]["incident"], st["zp"], al["zp"], st["cp"], al["cp"])
