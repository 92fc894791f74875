"""Write out the unrolled D3Q19 node update of ``discrete/lbm/kernels.py``.

Run ``python -m discrete.lbm.generate_kernel`` and paste the printed ``_node`` body over the one in
kernels.py when the lattice ordering or the collision changes (numba's on-disk cache needs the
kernel to live in a real source file, so it is generated once rather than at import).
"""
from discrete.lbm.lattice import C

I = " " * 4


def main() -> str:
    L = []
    for i in range(19):
        L.append(f"f{i} = load_src(fs, _U(ld[{i}] + z))")
    L.append("rho = " + " + ".join(f"f{i}" for i in range(19)))
    for a, n in enumerate("xyz"):
        terms = "".join((" + " if C[i, a] > 0 else " - ") + f"f{i}" for i in range(19) if C[i, a])
        L.append(f"j{n} = {terms.strip()}".replace("= + ", "= "))
    L.append("ir = 1.0 / rho")
    L.append("ux = jx * ir + 0.5 * gx")
    L.append("uy = jy * ir + 0.5 * gy")
    L.append("uz = jz * ir + 0.5 * gz")
    for a, b in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)]:
        terms = "".join((" + " if C[i, a] * C[i, b] > 0 else " - ") + f"f{i}"
                        for i in range(19) if C[i, a] * C[i, b])
        n = "xyz"[a] + "xyz"[b]
        diag = " - rho * (1.0 / 3.0)" if a == b else ""
        L.append(f"p{n} = {terms.strip()}".replace("= + ", "= ")
                 + f" - rho * u{'xyz'[a]} * u{'xyz'[b]}{diag}")
    L.append("pi2 = pxx * pxx + pyy * pyy + pzz * pzz + 2.0 * (pxy * pxy + pxz * pxz + pyz * pyz)")
    L.append("tau = 0.5 * (tau0 + np.sqrt(tau0 * tau0 + 25.45584412271571 * csmag2 * np.sqrt(pi2) * ir))")
    L.append("om = 1.0 / tau")
    # TRT: odd moments relax with om_m, (1/om - 1/2)(1/om_m - 1/2) = lam; BGK: om_m = om
    L.append("om_m = 1.0 / (0.5 + lam / (tau - 0.5)) if trt else om")
    L.append("a = 1.0 - 0.5 * (om + om_m)")
    L.append("b = 0.5 * (om_m - om)")
    L.append("fo = 3.0 * (1.0 - 0.5 * om) * rho")
    L.append("fo_m = 3.0 * (1.0 - 0.5 * om_m) * rho")
    L.append("ug = ux * gx + uy * gy + uz * gz")
    L.append("base = 1.0 - 1.5 * (ux * ux + uy * uy + uz * uz)")
    L.append("r0 = om * rho * (1.0 / 3.0)")
    L.append("r1 = om * rho * (1.0 / 18.0)")
    L.append("r2 = om * rho * (1.0 / 36.0)")
    L.append("q1 = om_m * rho * (1.0 / 18.0)")
    L.append("q2 = om_m * rho * (1.0 / 36.0)")
    # sol = 1, keep = 0: a solid node stores the rest equilibrium w_i (kernels._pair)
    L.append("keep = 1.0 - sol")
    L.append("store_dst(fd, _U(st[0] + z), keep * ((1.0 - om) * f0 + r0 * base - (1.0 / 3.0) * fo * ug) + sol * (1.0 / 3.0), 0)")
    for i in range(1, 19, 2):
        k = 1 if i < 7 else 2
        cu = " + ".join(f"u{'xyz'[a]}" if C[i, a] > 0 else f"-u{'xyz'[a]}" for a in range(3) if C[i, a])
        cg = " + ".join(f"g{'xyz'[a]}" if C[i, a] > 0 else f"-g{'xyz'[a]}" for a in range(3) if C[i, a])
        w = "(1.0 / 18.0)" if k == 1 else "(1.0 / 36.0)"
        L.append(f"_pair(fd, st[{i}] + z, st[{i + 1}] + z, {i}, {i + 1}, f{i}, f{i + 1}, {cu}, {cg}, r{k}, q{k}, {w}, fo, "
                 f"fo_m, ug, base, a, b, keep, sol)".replace("+ -", "- "))
    return "\n".join(I + ln for ln in L)


if __name__ == "__main__":
    print(main())
