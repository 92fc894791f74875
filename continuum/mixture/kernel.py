"""Numba kernels of the WWF finite-volume rows (see :mod:`continuum.mixture.equations` for
the equations, the unknowns and their layout).  Arrays and floats only: the parameters come
packed in ``prm`` (indices ``P_*``), the fields in the rows of ``F`` (indices ``F_*``)."""
from __future__ import annotations

import numba
import numpy as np

from continuum.closures.drag import drag_coefficient_kernel
from continuum.closures.rheology import shear_stress_kernel

NV = 6
S0 = 1e-15    #: sqrt(Pa): size below which sqrt(p_p) counts as zero (scales, steps)
PHI0 = 1e-15  #: size below which phi counts as zero (scales, steps)
PHI_CUT = 1e-8  #: grains are cut off (clear water) above the height where phi falls below

(P_DZ, P_D, P_RHO_S, P_RHO_F, P_ETA, P_GX, P_GN, P_DRHO, P_MU1, P_MU2, P_PHIM, P_A, P_B,
 P_LM_PREF, P_LM_FLOOR, P_SCHMIDT, P_INVENTORY, P_DRIFT_IN_DRAG, P_NGF_DIFF, P_NGF_BN) = range(20)
N_PRM = 20

FIELD_NAMES = ("us", "uf", "gam", "tau", "phi", "s", "p", "phif", "pf", "gs", "gf", "lm",
               "eta_t", "tf", "slip", "F", "k_unit", "re", "fd", "D", "tflow", "Ff", "r_cell",
               "wp", "imbalance", "ud", "udf", "fluidity")
(F_US, F_UF, F_GAM, F_TAU, F_PHI, F_S, F_P, F_PHIF, F_PF, F_GS, F_GF, F_LM, F_ETAT, F_TF,
 F_SLIP, F_F, F_KUNIT, F_RE, F_FD, F_D, F_TFLOW, F_FF, F_RCELL, F_WP, F_IMB, F_UD,
 F_UDF, F_G) = range(28)
N_FIELDS = 28


@numba.njit(cache=True)
def sg_weight(pe):
    """Exponential-fitting weight ``1/Pe - 1/(exp(Pe) - 1)``: 1/2 at 0, ``1/Pe`` at large Pe."""
    if pe < 1e-3:
        return 0.5 - pe / 12.0
    if pe > 700.0:
        return 1.0 / pe
    return 1.0 / pe - 1.0 / np.expm1(pe)


@numba.njit(cache=True)
def _mixing_length(phi, d, phi_m, pref, floor):
    deficit = phi_m - phi
    if deficit < 0.0:
        deficit = 0.0
    return max(pref * d * deficit**3, floor * d)


@numba.njit(cache=True)
def compute_fields(x, prm, law_id, fit_stiffness, n_top, n_ngf, F):
    """Every profile of the state ``x`` into ``F`` (``N_FIELDS x N``); face quantities at
    faces ``0..N-1`` (face ``N``, the free surface, carries no unknown).  ``fit_stiffness``
    in [0, 1] weighs the granular-pressure stiffness in the exponential fitting of the
    vertical balance (1 in the steady rows)."""
    n = x.size // NV
    dz, d, rho_s, rho_f, eta = prm[P_DZ], prm[P_D], prm[P_RHO_S], prm[P_RHO_F], prm[P_ETA]
    mu_1, mu_2, phi_m, a, b = prm[P_MU1], prm[P_MU2], prm[P_PHIM], prm[P_A], prm[P_B]
    drho, g_n = prm[P_DRHO], prm[P_GN]
    for i in range(n):
        F[F_US, i] = x[NV * i]
        F[F_UF, i] = x[NV * i + 1]
        w = x[NV * i + 2]  # signed square root of the solid shear rate
        F[F_GAM, i] = w * abs(w)
        F[F_TAU, i] = x[NV * i + 3]
        s = x[NV * i + 4]
        F[F_S, i] = s
        F[F_P, i] = s * s
        F[F_PHI, i] = x[NV * i + 5]
        F[F_SLIP, i] = F[F_US, i] - F[F_UF, i]
        F[F_WP, i] = abs(w)
    for i in range(n):
        if i == 0:
            F[F_PHIF, 0] = F[F_PHI, 0]
            base = F[F_P, 0] + 0.5 * (F[F_P, 0] - F[F_P, 1]) if n > 1 else F[F_P, 0]
            F[F_PF, 0] = max(base, F[F_P, 0])
            F[F_GS, 0] = F[F_US, 0] / (0.5 * dz)
            F[F_GF, 0] = F[F_UF, 0] / (0.5 * dz)
        else:
            # geometric mean of phi (exact midpoint value of the exponential tail) and
            # harmonic mean of p_p (the contact stress a face carries is limited by the
            # sparser layer: in an under-resolved tail the stress at a face scales with the
            # cell above); both second order where the profiles are smooth
            F[F_PHIF, i] = np.sqrt(F[F_PHI, i] * F[F_PHI, i - 1])
            psum = F[F_P, i] + F[F_P, i - 1]
            F[F_PF, i] = 2.0 * F[F_P, i] * F[F_P, i - 1] / psum if psum > 0.0 else 0.0
            F[F_GS, i] = (F[F_US, i] - F[F_US, i - 1]) / dz
            F[F_GF, i] = (F[F_UF, i] - F[F_UF, i - 1]) / dz
        phif = F[F_PHIF, i]
        lm = _mixing_length(phif, d, phi_m, prm[P_LM_PREF], prm[P_LM_FLOOR])
        F[F_LM, i] = lm
        # |dU_f/dz| smoothed below 1e-6 s-1 (eta_t there ~1e-9 Pa s, far below eta): the
        # drag law sees eta_t through the drift, so it must be differentiable through 0
        eta_t = (1.0 - phif) * rho_f * lm * lm * np.sqrt(F[F_GF, i] ** 2 + 1e-12)
        F[F_ETAT, i] = eta_t
        F[F_TF, i] = (eta + eta_t) * F[F_GF, i]
    for i in range(n):
        # turbulent drift of the grains, u_d = -(eta_t / (rho_f Sigma_s)) d ln(phi)/dz
        # (continuum.closures.turbulence), at faces
        if 0 < i < n_top and F[F_PHI, i] > 0.0 and F[F_PHI, i - 1] > 0.0:
            F[F_UDF, i] = -F[F_ETAT, i] / (rho_f * prm[P_SCHMIDT]) * (
                np.log(F[F_PHI, i]) - np.log(F[F_PHI, i - 1])) / dz
        else:
            F[F_UDF, i] = 0.0
    mu_max = mu_2 - 1e-3
    for i in range(n):
        # faces 0..n_ngf-1 carry the NGF fluidity as their unknown (gam = g mu, mu = tau/p_p);
        # the others the signed square root of the shear rate (g = gam / mu for output)
        mu_f = F[F_TAU, i] / F[F_PF, i] if F[F_PF, i] > 0.0 else 0.0
        mu_f = min(max(mu_f, 0.0), mu_max)
        if i < n_ngf:
            g = x[NV * i + 2]  # at the base face the NGF row drives it to zero
            F[F_G, i] = g
            F[F_GAM, i] = g * mu_f
            F[F_WP, i] = np.sqrt(abs(F[F_GAM, i]))
        else:
            F[F_G, i] = F[F_GAM, i] / mu_f if mu_f > 0.0 else 0.0
    for i in range(n):
        slipf = F[F_SLIP, 0] if i == 0 else 0.5 * (F[F_SLIP, i] + F[F_SLIP, i - 1])
        phif = F[F_PHIF, i]
        w_f = prm[P_DRIFT_IN_DRAG] * F[F_UDF, i]
        re_f = (1.0 - phif) * rho_f * np.sqrt(slipf**2 + w_f**2) * d / eta
        ff = drag_coefficient_kernel(law_id, phif, re_f)
        F[F_FF, i] = ff
        F[F_D, i] = 18.0 * eta * ff * F[F_ETAT, i] / (d * d * rho_f * prm[P_SCHMIDT])
        # cell drag: the relative velocity has the downstream slip and the vertical drift
        phi = F[F_PHI, i]
        ud_up = F[F_UDF, i + 1] if i + 1 < n else F[F_UDF, i]
        w_c = 0.5 * prm[P_DRIFT_IN_DRAG] * (F[F_UDF, i] + ud_up)
        F[F_UD, i] = w_c
        re = (1.0 - phi) * rho_f * np.sqrt(F[F_SLIP, i] ** 2 + w_c**2) * d / eta
        fc = drag_coefficient_kernel(law_id, phi, re)
        F[F_RE, i] = re
        F[F_F, i] = fc
        F[F_KUNIT, i] = 18.0 * (1.0 - phi) * eta * fc / (d * d)
        F[F_FD, i] = phi * F[F_KUNIT, i] * F[F_SLIP, i]
        # flow-rule stress, continued oddly about the yield stress for gam < 0
        sf = np.sqrt(F[F_PF, i])
        t = shear_stress_kernel(F[F_WP, i], sf, d, rho_s, eta, mu_1, mu_2, phi_m, a, b)
        if F[F_GAM, i] < 0.0:
            t = 2.0 * mu_1 * F[F_PF, i] - t
        F[F_TFLOW, i] = t
    for i in range(n):
        w_up = F[F_WP, i + 1] if i + 1 < n_top else F[F_WP, i]
        wc2 = 0.5 * (F[F_WP, i] ** 2 + w_up**2)
        F[F_RCELL, i] = np.sqrt(wc2) * np.sqrt(2.0 * eta + rho_s * d * d * wc2)
    # vertical imbalance at interior faces 1..N-1 (stored at index i for face i; 0 unused)
    c = drho * g_n * dz
    F[F_IMB, 0] = 0.0
    for i in range(1, n):
        diff = F[F_D, i]
        if fit_stiffness > 0.0 and F[F_PHIF, i] > 0.0:
            diff += fit_stiffness * 2.0 * F[F_PF, i] / F[F_PHIF, i]
        pe = c / max(diff, 1e-300)
        al = sg_weight(pe)
        wphi = al * F[F_PHI, i - 1] + (1.0 - al) * F[F_PHI, i]
        F[F_IMB, i] = (F[F_P, i] - F[F_P, i - 1]) + wphi * c + F[F_D, i] * (
            F[F_PHI, i] - F[F_PHI, i - 1])


@numba.njit(cache=True)
def x_w(F, i):
    """The signed square root of the shear rate at face ``i`` (the unknown)."""
    return F[F_WP, i] if F[F_GAM, i] >= 0.0 else -F[F_WP, i]


@numba.njit(cache=True)
def ngf_row(F, prm, i, shear):
    """Steady NGF row at face ``i`` (docs/ngf.md), relative to the size of its terms:
    ``A^2 d^2 g'' - (mu_2 - mu_1)(mu_1 - mu)/(mu_2 - mu) g - b_n sqrt(rho_s d^2/p_p) mu g^2``,
    with ``g = 0`` at the fixed base (face 0) and, at the top of the NGF zone, the fluidity
    ``gam/mu`` of the first face on the local rule."""
    if i == 0:
        return F[F_G, 0] / shear
    n = F.shape[1]
    dz, d = prm[P_DZ], prm[P_D]
    mu_1, mu_2 = prm[P_MU1], prm[P_MU2]
    g = F[F_G, i]
    g_dn = F[F_G, i - 1]
    g_up = F[F_G, i + 1] if i + 1 < n else g
    p = F[F_PF, i]
    mu = F[F_GAM, i] / g if g > 0.0 else (F[F_TAU, i] / p if p > 0.0 else 0.0)
    mu = min(max(mu, 0.0), mu_2 - 1e-3)
    c = (mu_2 - mu_1) * (mu_1 - mu) / (mu_2 - mu)
    k = prm[P_NGF_BN] * np.sqrt(prm[P_RHO_S] * d * d / p) * mu if p > 0.0 else 0.0
    lap = prm[P_NGF_DIFF] * (g_up - 2.0 * g + g_dn) / (dz * dz)
    scale = (prm[P_NGF_DIFF] * (abs(g_up) + 2.0 * abs(g) + abs(g_dn)) / (dz * dz)
             + abs(c) * abs(g) + k * g * g + 1e-12 * shear)
    return (lap - c * g - k * g * g) / scale


@numba.njit(cache=True)
def grain_flux(F, prm, n_top, i):
    """Vertical grain flux at face ``i``; zero at the base and at the top of the grains."""
    if i <= 0 or i >= n_top:
        return 0.0
    d = prm[P_D]
    return -F[F_IMB, i] / prm[P_DZ] * d * d / (18.0 * prm[P_ETA] * F[F_FF, i])


@numba.njit(cache=True)
def compute_residual(F, Fold, prm, sc, stress, velocity, shear, n_static, n_top, n_ngf,
                     transient, dt, R, scaled):
    """Residual rows into ``R`` (length ``NV N``).  ``sc`` holds the frozen per-cell scales
    (rows: pressure, momentum, packing, branch, conservation).  Cells ``n_top..N-1`` hold
    clear water (no grains: ``phi = p_p = tau = 0``, ``u_s`` the velocity of a test grain)."""
    n = F.shape[1]
    dz, rho_s, rho_f, g_x = prm[P_DZ], prm[P_RHO_S], prm[P_RHO_F], prm[P_GX]
    phi_m, a = prm[P_PHIM], prm[P_A]
    total = 0.0
    for i in range(n_top):
        total += F[F_PHI, i]
    for i in range(n):
        phi = F[F_PHI, i]
        tfnext = F[F_TF, i + 1] if i + 1 < n else 0.0
        r2 = (tfnext - F[F_TF, i]) / dz + (1.0 - phi) * rho_f * g_x + F[F_FD, i]
        r3 = F[F_GS, i] - F[F_GAM, i]
        if transient:
            r2 -= rho_f * (1.0 - phi) * (F[F_UF, i] - Fold[F_UF, i]) / dt
        if i >= n_top:  # clear water: no grain stress, no shear unknown to speak of
            R[NV * i + 2] = x_w(F, i) / np.sqrt(shear)
            test = rho_s * g_x - F[F_KUNIT, i] * F[F_SLIP, i]
            if transient:
                test -= rho_s * (F[F_US, i] - Fold[F_US, i]) / dt
            r1 = test / (rho_s * g_x)
            r4 = F[F_TAU, i] / stress
            r5 = F[F_S, i] / S0
            r6 = F[F_PHI, i] / PHI0
            R[NV * i] = r1
            R[NV * i + 1] = r2 * dz / stress if scaled else r2
            R[NV * i + 3], R[NV * i + 4], R[NV * i + 5] = r4, r5, r6
            continue
        tnext = F[F_TAU, i + 1] if i + 1 < n_top else 0.0
        r1 = (tnext - F[F_TAU, i]) / dz + phi * rho_s * g_x - F[F_FD, i]
        if i < n_ngf:
            r4 = ngf_row(F, prm, i, shear)
        elif i < n_static:
            r4 = x_w(F, i) / np.sqrt(shear)
        else:
            r4 = (F[F_TFLOW, i] - F[F_TAU, i]) / sc[3, i]
        r6 = F[F_S, i] * (phi_m - phi) - a * F[F_RCELL, i] * phi
        if transient:
            r1 -= rho_s * phi * (F[F_US, i] - Fold[F_US, i]) / dt
            r5 = ((phi - Fold[F_PHI, i]) * dz / dt + grain_flux(F, prm, n_top, i + 1)
                  - grain_flux(F, prm, n_top, i))
            s5 = sc[4, i]
        elif i < n_top - 1:
            r5 = F[F_IMB, i + 1]
            s5 = sc[0, i]
        else:
            r5 = total * dz - prm[P_INVENTORY]
            s5 = prm[P_INVENTORY]
        if scaled:
            R[NV * i] = r1 * dz / sc[1, i]
            R[NV * i + 1] = r2 * dz / stress
            R[NV * i + 2] = r3 * dz / velocity
            R[NV * i + 3] = r4
            R[NV * i + 4] = r5 / s5
            R[NV * i + 5] = r6 / sc[2, i]
        else:
            R[NV * i], R[NV * i + 1], R[NV * i + 2] = r1, r2, r3
            R[NV * i + 3], R[NV * i + 4], R[NV * i + 5] = r4, r5, r6
