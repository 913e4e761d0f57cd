#!/usr/bin/env python3
"""Writes tests/data/published/HMMWV_Pac02Tire.mfpy.csv: an independent MF 5.2 evaluation of
Project Chrono's published PAC2002 file by MFPy (jmcavalcante/MFPy), for the test that holds
`bristle mf-eval` to it (tests/characterize.rs, `mf_eval_equals_mfpy_on_a_published_pac2002_file`).

Usage: scripts/mfpy-reference.py MFPY_CHECKOUT [OUT.csv]

MFPY_CHECKOUT is a checkout of https://github.com/jmcavalcante/MFPy (the reference was written
from commit b5341213ab17f96c5abb5f397118963e05b30373). The script copies its `mfpy` package to a
temporary directory and corrects the three places where MFPy departs from the MF 5.2 equations
(Pacejka 2006, sect. 4.3.2), each a one-line change named below; nothing else of MFPy changes:

  1. (4.E14) E_x <= 1: MFPy does not clip E_x (the file's PEX2, PEX3 give E_x = 1.28 at 1.5 FNOMIN);
  2. (4.E76) s = R0 (SSZ1 + SSZ2 F_y / F'z0 + ...): MFPy divides by FNOMIN, not F'z0 = LFZO FNOMIN;
  3. (4.E77)/(4.E78) alpha_t,eq = atan(sqrt(tan^2 alpha_t + (Kx/Ky)^2 kappa^2)) sgn(alpha_t):
     MFPy takes the MF 6.1 form sqrt(alpha_t^2 + (Kx/Ky)^2 kappa^2), without the tangent.

MFPy also evaluates the aligning moment with the lateral force at zero camber (F_y0, K_y, B_y,
C_y, S_Hy, S_Vy, F_y and S_Vyk all at gamma = 0), where PAC2002 readers (Project Chrono's
ChPac02Tire) and bristle use them at the actual camber: the test compares M_z at gamma = 0 only.
F_x and F_y are compared at every camber.

The published file has no FITTYP (its PROPERTY_FILE_FORMAT = 'PAC2002' says what it is); MFPy
needs one, so the script gives MFPy a copy with `FITTYP = 6` added to [MODEL].
"""

import os
import shutil
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
TIR = os.path.join(HERE, "..", "tests", "data", "published", "HMMWV_Pac02Tire.tir")
CORRECTIONS = [
    (
        "equations.py",
        "*(1-pex4*np.sign(kappax))*lambda_Ex #(4.E14)",
        "*(1-pex4*np.sign(kappax))*lambda_Ex #(4.E14)\n        Ex = np.minimum(Ex, 1.0)",
    ),
    ("equations.py", "ssz2*(FY/FZ0)", "ssz2*(FY/FZ0_)"),
    (
        "equations.py",
        "alpha_teq   =    (alphat**2 + (Kx/(Ky + epsilon*np.where(Ky==0,1,0) ))**2*kappa**2)**0.5",
        "alpha_teq   =    np.arctan((np.tan(alphat)**2 + (Kx/(Ky + epsilon*np.where(Ky==0,1,0) ))**2*kappa**2)**0.5)",
    ),
    (
        "equations.py",
        "alpha_req   =    (alphar**2 + (Kx/(Ky + epsilon*np.where(Ky==0,1,0) ))**2*kappa**2)**0.5",
        "alpha_req   =    np.arctan((np.tan(alphar)**2 + (Kx/(Ky + epsilon*np.where(Ky==0,1,0) ))**2*kappa**2)**0.5)",
    ),
]


def corrected_mfpy(checkout, tmp):
    pkg = os.path.join(tmp, "mfpy")
    shutil.copytree(os.path.join(checkout, "mfpy"), pkg)
    for name, old, new in CORRECTIONS:
        path = os.path.join(pkg, name)
        text = open(path).read()
        if text.count(old) != 1:
            sys.exit(f"{name}: expected exactly one `{old}` (another MFPy commit?)")
        open(path, "w").write(text.replace(old, new))
    sys.path.insert(0, tmp)
    from mfpy import preprocessing, solve

    return preprocessing, solve


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    out = sys.argv[2] if len(sys.argv) == 3 else TIR.replace(".tir", ".mfpy.csv")
    with tempfile.TemporaryDirectory() as tmp:
        preprocessing, solve = corrected_mfpy(sys.argv[1], tmp)
        text = open(TIR).read()
        with_fittyp = os.path.join(tmp, "with_fittyp.tir")
        open(with_fittyp, "w").write(text.replace("[MODEL]\n", "[MODEL]\nFITTYP = 6\n", 1))
        tir = preprocessing.read_tir(with_fittyp)
        fnomin = tir.VERTICAL.FNOMIN
        sl, alpha_deg, gamma_deg, fz = (
            g.ravel()
            for g in np.meshgrid(
                np.linspace(-0.3, 0.3, 7),
                np.linspace(-12.0, 12.0, 7),
                [-3.0, 0.0, 3.0],
                [0.5 * fnomin, fnomin, 1.5 * fnomin],
                indexing="ij",
            )
        )
        n = len(sl)
        r = solve(
            (np.radians(alpha_deg), sl, np.radians(gamma_deg), fz, np.full(n, tir.MODEL.LONGVL)),
            tir,
        )
        with open(out, "w") as f:
            f.write("sl,alpha_deg,gamma_deg,fz,fx,fy,mz\n")
            for row in zip(sl, alpha_deg, gamma_deg, fz, r.FX, r.FY, r.MZ):
                f.write(",".join(repr(float(v)) for v in row) + "\n")
    print(f"{out}: {n} points")


if __name__ == "__main__":
    main()
