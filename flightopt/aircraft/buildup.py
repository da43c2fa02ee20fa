"""ADMIRE aerodynamic coefficient build-up (SPEC §3–§4): the six body-axis coefficients.

This module is the literal transcription of the Mach-regime blocks of the project's ADMIRE
specification (``shared/admire/SPEC.md``, §4, written from ADMIRE 4.1), evaluated with the
GAM tables of ``aerodata.npz``. All angles are in **degrees** here and every "per rad" table
is multiplied by ADMIRE's own constant ``KAPPA = 0.017453293`` (not π/180), as ADMIRE does.
The regimes use the same strict and non-strict inequalities as ADMIRE, so the coefficients
jump at M = 0.4, 0.5 and 1.4 where ADMIRE's do.

The terms that depend on the *lagged* quantities (α̇c, β̇c, n_z and q̇, SPEC §9.3) are returned
separately as sensitivities, so that the equations of motion can solve the resulting implicit
equations without evaluating the tables again:

    CN = CN0 + s_CN_adot·α̇c + s_CN_nz·(n_z − 1) + s_CN_qdot·q̇ ,  likewise Cm;
    CC = CC0 + s_CC_bdot·β̇c ,  likewise Cl and Cn.

The uncertainty terms of SPEC §4.7 (all zero in nominal ADMIRE) are added by
:func:`uncertainty_kernel` to the base moments, only when one of them is nonzero, so that the
nominal coefficients are bit-identical to the build-up without them.
"""

from ._jit import jit
from .tables import Tab, cached_lookup_kernel

__all__ = ["KAPPA", "N_PARTS", "PART_NAMES", "UNCERTAINTY_NAMES", "N_UNCERTAINTY", "buildup_kernel",
           "force_kernel", "uncertainty_kernel"]

KAPPA = 0.017453293
"""ADMIRE's degree-to-radian constant (SPEC §1.2); deliberately not π/180."""

PART_NAMES = (
    "CT", "CN0", "Cm0", "CC0", "Cl0", "Cn0",
    "CN_adot", "CN_nz", "CN_qdot", "Cm_adot", "Cm_nz", "Cm_qdot", "CC_bdot", "Cl_bdot", "Cn_bdot",
)
N_PARTS = len(PART_NAMES)

UNCERTAINTY_NAMES = (
    "dCm_alpha", "dCm_q", "dCm_dne", "dCm_dey", "dCm_dei",
    "dCl_beta", "dCl_p", "dCl_r", "dCl_day", "dCl_dai", "dCl_dr",
    "dCn_0", "dCn_beta", "dCn_p", "dCn_r", "dCn_dna", "dCn_dr",
)
N_UNCERTAINTY = len(UNCERTAINTY_NAMES)
"""ADMIRE's aerodynamic uncertainty terms (SPEC §4.7), in the order of :func:`uncertainty_kernel`.

Angle derivatives are per rad (they multiply an angle in degrees times κ), rate derivatives
per unit nondimensional rate (p·b/(2V), q·c̄/(2V), r·b/(2V)); ``dCn_0`` is a yawing-moment offset."""


@jit
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@jit(nrt=False)
def _t1(c, t, a):
    return cached_lookup_kernel(c, t, a, 0.0, 0.0, 0.0)


@jit(nrt=False)
def _t2(c, t, a, b):
    return cached_lookup_kernel(c, t, a, b, 0.0, 0.0)


@jit(nrt=False)
def _t3(c, t, a, b, z):
    return cached_lookup_kernel(c, t, a, b, z, 0.0)


@jit(nrt=False)
def _t4(c, t, a, b, z, w):
    return cached_lookup_kernel(c, t, a, b, z, w)


@jit(nrt=False)
def _ct(c, M, hkm, al, aa, ab, dei, dey, de, adai, aday, dn, dle, adr, ldg):
    """Tangential force coefficient CT, SPEC §4.1."""
    k = Tab
    if M <= 0.4:
        eo = _t1(c, k.ctdeyode, M)
        ei = 1.0 - eo
        return (
            _t1(c, k.ctzero, M) + _t2(c, k.cth, hkm, M)
            + _t1(c, k.ctal, al)
            + _t2(c, k.ctdeal, dei, al) * ei
            + _t2(c, k.ctdeal, dey, al) * eo
            + _t3(c, k.ctdnde, dn, de, al)
            + _t2(c, k.ctdnal, dn, al)
            + _t2(c, k.ctdleal, dle, al) + _t2(c, k.ctlednal, dn, al) * (dle / 27.0)
            + _t2(c, k.ctlst, ab, al) * ldg
            + _t2(c, k.ctbeta, dn, al) * _t1(c, k.ctkb, ab)
            + _t2(c, k.ctdaal, adai, aa) * ei + _t2(c, k.ctdaal, aday, aa) * eo
            + _t2(c, k.ctmdr, adr, M)
            + _t1(c, k.cthzero, al) + _t2(c, k.cthdn, dn, al) + _t2(c, k.cthde, de, al)
        )
    if M < 0.5:
        wl = (0.5 - M) * 10.0
        wh = (M - 0.4) * 10.0
        eol = _t1(c, k.ctdeyode, 0.4)
        eoh = _t1(c, k.ctdeyode, 0.5)
        eil = 1.0 - eol
        eih = 1.0 - eoh
        return (
            _t1(c, k.ctzero, M) + _t2(c, k.cth, hkm, M)
            + _t1(c, k.ctal, al) * wl + _t2(c, k.ctma, 0.5, al) * wh
            + _t2(c, k.ctdeal, dei, al) * eil * wl + _t3(c, k.ctmdea, 0.5, dei, al) * eih * wh
            + _t2(c, k.ctdeal, dey, al) * eol * wl + _t3(c, k.ctmdea, 0.5, dey, al) * eoh * wh
            + _t3(c, k.ctdnde, dn, de, al) * wl
            + _t2(c, k.ctdnal, dn, al) * wl + _t3(c, k.ctmdna, 0.5, dn, al) * wh
            + (_t2(c, k.ctdleal, dle, al) + _t2(c, k.ctlednal, dn, al) * (dle / 27.0)) * wl
            + _t3(c, k.ctmdlea, 0.5, dle, al) * wh
            + _t2(c, k.ctlst, ab, al) * ldg
            + _t2(c, k.ctbeta, dn, al) * _t1(c, k.ctkb, ab) * wl
            + (_t2(c, k.ctdaal, adai, aa) * eil + _t2(c, k.ctdaal, aday, aa) * eol) * wl
            + (_t2(c, k.ctdam, adai, 0.5) * eih + _t2(c, k.ctdam, aday, 0.5) * eoh) * wh
            + _t2(c, k.ctmdr, adr, M)
        )
    eo = _t1(c, k.ctdeyode, M)
    ei = 1.0 - eo
    return (
        _t1(c, k.ctzero, M) + _t2(c, k.cth, hkm, M)
        + _t2(c, k.ctma, M, al)
        + _t3(c, k.ctmdea, M, dei, al) * ei + _t3(c, k.ctmdea, M, dey, al) * eo
        + _t3(c, k.ctmdna, M, dn, al)
        + _t3(c, k.ctmdlea, M, dle, al)
        + _t2(c, k.ctlst, ab, al) * ldg
        + _t2(c, k.ctdam, adai, M) * ei + _t2(c, k.ctdam, aday, M) * eo
        + _t2(c, k.ctmdr, adr, M)
    )


@jit(nrt=False)
def _cn(c, M, qa, al, aa, ab, dei, dey, de, dn, dle, cai, qc, ldg, out):
    """Normal force coefficient CN, SPEC §4.2: out[1] base, out[6:9] lag sensitivities."""
    k = Tab
    eo = _t2(c, k.cndeyode, aa, M)
    ei = 1.0 - eo
    common = _t1(c, k.cnzero, M) + _t2(c, k.cnezero, qa, M)
    if M <= 0.4:
        c0 = _t2(c, k.cndeal, 0.0, al)
        val = (
            common
            + c0 * _t2(c, k.cnea, qa, M)
            + (_t2(c, k.cndeal, dei, al) - c0) * ei * _t2(c, k.cnedei, qa, M)
            + (_t2(c, k.cndeal, dey, al) - c0) * eo * _t2(c, k.cnedey, qa, M)
            + _t3(c, k.cndnde, dn, de, al)
            + _t2(c, k.cndnal, dn, al) * _t2(c, k.cnedn, qa, M)
            + (_t1(c, k.cndleal, al) + _t2(c, k.cndldnal, dn, al) + _t2(c, k.cndldeal, de, al))
            * (dle / 27.0)
            + _t2(c, k.cncai, cai, al)
            + _t2(c, k.cnbeta, dn, al) * _t1(c, k.cnkb, ab)
            + _t2(c, k.cnlst, ab, al) * ldg
            + _t1(c, k.cnqal, aa) * qc * _t2(c, k.cneq, qa, M)
            + _t1(c, k.cnhzero, al) + _t2(c, k.cnhdn, dn, al) + _t2(c, k.cnhde, de, al)
        )
    elif M < 0.5:
        wl = (0.5 - M) / 0.1
        wh = (M - 0.4) / 0.1
        c0 = _t2(c, k.cndeal, 0.0, al)
        h0 = _t3(c, k.cnmdea, 0.5, 0.0, al)
        val = (
            common
            + (c0 * wl + h0 * wh) * _t2(c, k.cnea, qa, M)
            + ((_t2(c, k.cndeal, dei, al) - c0) * wl + (_t3(c, k.cnmdea, 0.5, dei, al) - h0) * wh)
            * ei * _t2(c, k.cnedei, qa, M)
            + ((_t2(c, k.cndeal, dey, al) - c0) * wl + (_t3(c, k.cnmdea, 0.5, dey, al) - h0) * wh)
            * eo * _t2(c, k.cnedey, qa, M)
            + _t3(c, k.cndnde, dn, de, al) * wl
            + (_t2(c, k.cndnal, dn, al) * wl + _t3(c, k.cndnh, al, dn, 0.5) * wh)
            * _t2(c, k.cnedn, qa, M)
            + (_t1(c, k.cndleal, al) + _t2(c, k.cndldnal, dn, al) + _t2(c, k.cndldeal, de, al))
            * (dle / 27.0) * wl
            + _t3(c, k.cnmdlea, 0.5, dle, al) * wh
            + _t2(c, k.cncai, cai, al)
            + _t2(c, k.cnbeta, dn, al) * _t1(c, k.cnkb, ab) * wl
            + _t2(c, k.cnlst, ab, al) * ldg
            + (_t1(c, k.cnqal, aa) * wl + _t2(c, k.cnqam, al, 0.5) * wh) * qc
            * _t2(c, k.cneq, qa, M)
        )
    else:
        h0 = _t3(c, k.cnmdea, M, 0.0, al)
        val = (
            common
            + h0 * _t2(c, k.cnea, qa, M)
            + (_t3(c, k.cnmdea, M, dei, al) - h0) * ei * _t2(c, k.cnedei, qa, M)
            + (_t3(c, k.cnmdea, M, dey, al) - h0) * eo * _t2(c, k.cnedey, qa, M)
            + _t3(c, k.cndnh, al, dn, M) * _t2(c, k.cnedn, qa, M)
            + _t3(c, k.cnmdlea, M, dle, al)
            + _t2(c, k.cncai, cai, al)
            + _t2(c, k.cnlst, ab, al) * ldg
            + _t2(c, k.cnqam, al, M) * qc * _t2(c, k.cneq, qa, M)
        )
    out[1] = val
    out[6] = _t2(c, k.cnadam, aa, M)
    out[7] = _t2(c, k.cnenz, qa, M)
    out[8] = _t2(c, k.cneqd, qa, M)


@jit(nrt=False)
def _cm(c, M, qa, al, aa, ab, dei, dey, de, adai, aday, dn, dle, cai, qc, ldg, out):
    """Pitching moment coefficient Cm (aerodynamic reference point), SPEC §4.3."""
    k = Tab
    eo = _t2(c, k.cpmdeyod, aa, M)
    ei = 1.0 - eo
    common = _t1(c, k.cpmzero, M) + _t2(c, k.cpmezero, qa, M)
    edle = (_t2(c, k.cpmedlei, qa, M) + _t2(c, k.cpmedley, qa, M)) * dle * KAPPA
    cai_terms = _t2(c, k.cpmcai, cai, al) + _t3(c, k.cpmcaidn, dn, cai, al)
    if M <= 0.4:
        c0 = _t2(c, k.cpmdeal, 0.0, al)
        val = (
            common
            + c0 + _t2(c, k.cpmea, qa, M) * al * KAPPA
            + (_t2(c, k.cpmdeal, dei, al) - c0) * ei * _t2(c, k.cpmedei, qa, M)
            + (_t2(c, k.cpmdeal, dey, al) - c0) * eo * _t2(c, k.cpmedey, qa, M)
            + _t3(c, k.cpmdnde, dn, de, al)
            + _t2(c, k.cpmdnal, dn, al) * _t2(c, k.cpmedn, qa, M)
            + (_t1(c, k.cpmdlal, al) + _t2(c, k.cpmdldea, de, al) + _t2(c, k.cpmdldna, dn, al))
            * (dle / 27.0)
            + edle
            + _t2(c, k.cpmlst, ab, al) * ldg
            + cai_terms
            + _t3(c, k.cpmbeta, ab, dn, al)
            + _t2(c, k.cpmdaal, adai, al) * ei + _t2(c, k.cpmdaal, aday, al) * eo
            + (_t1(c, k.cpmqal, al) + _t2(c, k.cpmqdnal, dn, al)) * qc * _t2(c, k.cpmeq, qa, M)
            + _t1(c, k.cpmhzero, al) + _t2(c, k.cpmhdn, dn, al) + _t2(c, k.cpmhde, de, al)
        )
    elif M < 0.5:
        wl = (0.5 - M) / 0.1
        wh = (M - 0.4) / 0.1
        eol = _t2(c, k.cpmdeyod, aa, 0.4)
        eil = 1.0 - eol
        c0 = _t2(c, k.cpmdeal, 0.0, al)
        h0 = _t3(c, k.cpmmdea, 0.5, 0.0, al)
        val = (
            common
            + c0 * wl + h0 * wh + _t2(c, k.cpmea, qa, M) * al * KAPPA
            + ((_t2(c, k.cpmdeal, dei, al) - c0) * wl
               + (_t3(c, k.cpmmdea, 0.5, dei, al) - h0) * wh) * ei * _t2(c, k.cpmedei, qa, M)
            + ((_t2(c, k.cpmdeal, dey, al) - c0) * wl
               + (_t3(c, k.cpmmdea, 0.5, dey, al) - h0) * wh) * eo * _t2(c, k.cpmedey, qa, M)
            + _t3(c, k.cpmdnde, dn, de, al) * wl
            + (_t2(c, k.cpmdnal, dn, al) * wl + _t3(c, k.cpmmdna, 0.5, dn, al) * wh)
            * _t2(c, k.cpmedn, qa, M)
            + (_t1(c, k.cpmdlal, al) + _t2(c, k.cpmdldea, de, al) + _t2(c, k.cpmdldna, dn, al))
            * (dle / 27.0) * wl
            + _t3(c, k.cpmmdlea, 0.5, dle, al) * wh
            + edle
            + _t2(c, k.cpmlst, ab, al) * ldg
            + cai_terms
            + _t3(c, k.cpmbeta, ab, dn, al) * wl
            + (_t2(c, k.cpmdaal, adai, al) * eil + _t2(c, k.cpmdaal, aday, al) * eol) * wl
            + ((_t1(c, k.cpmqal, al) + _t2(c, k.cpmqdnal, dn, al)) * wl
               + _t2(c, k.cpmqam, al, 0.5) * wh) * qc * _t2(c, k.cpmeq, qa, M)
        )
    else:
        h0 = _t3(c, k.cpmmdea, M, 0.0, al)
        val = (
            common
            + h0 + _t2(c, k.cpmea, qa, M) * al * KAPPA
            + (_t3(c, k.cpmmdea, M, dei, al) - h0) * ei * _t2(c, k.cpmedei, qa, M)
            + (_t3(c, k.cpmmdea, M, dey, al) - h0) * eo * _t2(c, k.cpmedey, qa, M)
            + _t3(c, k.cpmmdna, M, dn, al) * _t2(c, k.cpmedn, qa, M)
            + _t3(c, k.cpmmdlea, M, dle, al)
            + edle
            + _t2(c, k.cpmlst, ab, al) * ldg
            + cai_terms
            + _t2(c, k.cpmqam, al, M) * qc * _t2(c, k.cpmeq, qa, M)
        )
    out[2] = val
    out[9] = _t2(c, k.cpmadam, aa, M)
    out[10] = _t2(c, k.cpmenz, qa, M)
    out[11] = _t2(c, k.cpmeqd, qa, M)


@jit(nrt=False)
def _cc(c, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dn, dna, dle,
        dr, cai, pc, rc, ldg, out):
    """Side force coefficient CC (positive to the left), SPEC §4.4."""
    k = Tab
    eo = _t1(c, k.ccdayod, M)
    ei = 1.0 - eo
    if M <= 0.4:
        val = (
            _t2(c, k.ccbal, ab, al) * sb * _t2(c, k.cceb, qa, M)
            + _t2(c, k.ccblst, ldg, al) * be * KAPPA * ldg
            + (_t3(c, k.ccdeb, ab, dei, al) * ei + _t3(c, k.ccdeb, ab, dey, al) * eo) * sb
            + _t3(c, k.ccdnb, ab, dn, al) * sb
            + _t3(c, k.ccdleb, dle, ab, al) * sb
            + _t2(c, k.ccbcai, cai, al) * be * KAPPA
            + _t3(c, k.ccbdral, ab, dr, al) * _t2(c, k.ccedr, qa, M)
            + (_t2(c, k.ccdaal, adai, al) * sai
               + (_t2(c, k.ccdal, dei, al) - _t2(c, k.ccdal, 0.0, al)) * dai * KAPPA)
            * ei * _t2(c, k.ccedai, qa, M)
            + _t1(c, k.ccdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei
            + (_t2(c, k.ccdaal, aday, al) * say
               + (_t2(c, k.ccdal, dey, al) - _t2(c, k.ccdal, 0.0, al)) * day * KAPPA) * eo
            + _t2(c, k.cceday, qa, M) * day * KAPPA
            + _t1(c, k.ccdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo
            + _t2(c, k.ccdnaal, dn, al) * dna * KAPPA
            + _t1(c, k.ccpal, al) * pc
            + _t2(c, k.ccpba, ab, al) * pc
            + _t2(c, k.ccral, dn, al) * rc
            + _t2(c, k.ccrba, ab, aa) * rc
        )
        sens = _t1(c, k.ccbdl, al)
    elif M < 0.5:
        wl = (0.5 - M) * 10.0
        wh = (M - 0.4) * 10.0
        val = (
            (_t2(c, k.ccbal, ab, al) * sb * wl + _t2(c, k.ccbma, 0.5, al) * be * KAPPA * wh)
            * _t2(c, k.cceb, qa, M)
            + _t2(c, k.ccblst, ldg, al) * be * KAPPA * ldg
            + (_t3(c, k.ccdeb, ab, dei, al) * ei + _t3(c, k.ccdeb, ab, dey, al) * eo) * sb
            + _t3(c, k.ccdnb, ab, dn, al) * sb
            + _t3(c, k.ccdleb, dle, ab, al) * sb * wl
            + _t2(c, k.ccbdle, 0.5, al) * be * KAPPA * (dle / 27.0) * wh
            + _t2(c, k.ccbcai, cai, al) * be * KAPPA
            + (_t3(c, k.ccbdral, ab, dr, al) * wl + _t2(c, k.ccdram, al, 0.5) * dr * KAPPA * wh)
            * _t2(c, k.ccedr, qa, M)
            + ((_t2(c, k.ccdaal, adai, al) * sai
                + (_t2(c, k.ccdal, dei, al) - _t2(c, k.ccdal, 0.0, al)) * dai * KAPPA) * wl
               + (_t3(c, k.ccmdaa, 0.5, adai, al) * sai
                  + (_t3(c, k.ccda, 0.5, dei, al) - _t3(c, k.ccda, 0.5, 0.0, al)) * dai * KAPPA)
               * wh) * ei * _t2(c, k.ccedai, qa, M)
            + _t1(c, k.ccdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei * wl
            + ((_t2(c, k.ccdaal, aday, al) * say
                + (_t2(c, k.ccdal, dey, al) - _t2(c, k.ccdal, 0.0, al)) * day * KAPPA) * wl
               + (_t3(c, k.ccmdaa, 0.5, aday, al) * say
                  + (_t3(c, k.ccda, 0.5, dey, al) - _t3(c, k.ccda, 0.5, 0.0, al)) * day * KAPPA)
               * wh) * eo
            + _t2(c, k.cceday, qa, M) * day * KAPPA
            + _t1(c, k.ccdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo * wl
            + (_t2(c, k.ccdnaal, dn, al) * wl + _t2(c, k.ccdnaam, al, 0.5) * wh) * dna * KAPPA
            + (_t1(c, k.ccpal, al) * wl + _t2(c, k.ccpam, al, 0.5) * wh) * pc
            + _t2(c, k.ccpba, ab, al) * pc * wl
            + (_t2(c, k.ccral, dn, al) * wl + _t1(c, k.ccrm, 0.5) * wh) * rc
            * _t2(c, k.ccer, M, qa)
            + _t2(c, k.ccrba, ab, aa) * rc * wl
        )
        sens = _t1(c, k.ccbdl, al) * wl + _t2(c, k.ccbdh, al, 0.5) * wh
    else:
        common = (
            _t2(c, k.ccbma, M, al) * be * KAPPA * _t2(c, k.cceb, qa, M)
            + _t2(c, k.ccblst, ldg, al) * be * KAPPA * ldg
            + (_t3(c, k.ccdeb, ab, dei, al) * ei + _t3(c, k.ccdeb, ab, dey, al) * eo) * sb
            * _t1(c, k.ccbkm, M)
            + _t3(c, k.ccdnb, ab, dn, al) * sb
            + _t2(c, k.ccbdle, M, al) * be * KAPPA * (dle / 27.0)
            + _t2(c, k.ccbcai, cai, al) * be * KAPPA
            + _t2(c, k.ccdram, al, M) * dr * KAPPA * _t2(c, k.ccedr, qa, M)
            + _t2(c, k.ccdnaam, al, M) * dna * KAPPA
            + _t2(c, k.ccpam, al, M) * pc
        )
        if M <= 1.4:
            val = (
                common
                + (_t3(c, k.ccmdaa, M, adai, al) * sai
                   + (_t3(c, k.ccda, M, dei, al) - _t3(c, k.ccda, M, 0.0, al)) * dai * KAPPA)
                * ei * _t2(c, k.ccedai, qa, M)
                + (_t3(c, k.ccmdaa, M, aday, al) * say
                   + (_t3(c, k.ccda, M, dey, al) - _t3(c, k.ccda, M, 0.0, al)) * day * KAPPA) * eo
                + _t2(c, k.cceday, qa, M) * day * KAPPA
                + _t1(c, k.ccrm, M) * rc
            )
        else:
            val = (
                common
                + _t3(c, k.ccda, M, dei, al) * dai * KAPPA * ei * _t2(c, k.ccedai, qa, M)
                + (_t3(c, k.ccda, M, dey, al) * eo + _t2(c, k.cceday, qa, M)) * day * KAPPA
                + _t1(c, k.ccrm, M) * rc * _t2(c, k.ccer, M, qa)
            )
        sens = _t2(c, k.ccbdh, al, M)
    out[3] = val
    out[12] = sens


@jit(nrt=False)
def _cl(c, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dn, dna, dle,
        dr, pc, rc, ldg, out):
    """Rolling moment coefficient Cl (aerodynamic reference point), SPEC §4.5."""
    k = Tab
    eo = _t1(c, k.crmdayod, M)
    ei = 1.0 - eo
    rdem = _t1(c, k.crmrdem, M) * _t1(c, k.crmrka, aa) * (ei * (dei / 30.0) + eo * (dey / 30.0)) * rc
    if M <= 0.4:
        val = (
            _t1(c, k.crmzero, aa)
            + _t2(c, k.crmbal, ab, al) * sb + _t2(c, k.crmeb, qa, M) * be * KAPPA
            + (_t4(c, k.crmdeb, ab, dei, dn, al) * ei + _t4(c, k.crmdeb, ab, dey, dn, al) * eo) * sb
            + _t3(c, k.crmdnb, ab, dn, al) * sb
            + (_t4(c, k.crmdleb, dle, ab, dei, al) * ei + _t4(c, k.crmdleb, dle, ab, dey, al) * eo)
            * sb
            + _t2(c, k.crmblst, ldg, al) * be * KAPPA * ldg
            + _t3(c, k.crmbdral, ab, dr, al) * _t2(c, k.crmedr, qa, M)
            + (_t2(c, k.crmdaal, adai, al) * sai
               + (_t2(c, k.crmdal, dei, al) - _t2(c, k.crmdal, 0.0, al)) * dai * KAPPA)
            * ei * _t2(c, k.crmedai, qa, M)
            + _t1(c, k.crmdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei
            + (_t2(c, k.crmdaal, aday, al) * say
               + (_t2(c, k.crmdal, dey, al) - _t2(c, k.crmdal, 0.0, al)) * day * KAPPA)
            * eo * _t2(c, k.crmeday, qa, M)
            + _t1(c, k.crmdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo
            + _t2(c, k.crmdnaal, dn, al) * dna * KAPPA
            + _t2(c, k.crmpal, dn, al) * pc * _t2(c, k.crmep, qa, M)
            + _t2(c, k.crmpba, ab, al) * pc
            + _t2(c, k.crmral, dn, al) * rc
            + _t2(c, k.crmrba, ab, al) * rc
            + rdem
        )
        sens = _t1(c, k.crmbdl, al)
    elif M < 0.5:
        wl = (0.5 - M) * 10.0
        wh = (M - 0.4) * 10.0
        eo4 = _t1(c, k.crmdayod, 0.4)
        eo5 = _t1(c, k.crmdayod, 0.5)
        val = (
            _t1(c, k.crmzero, aa) * wl
            + _t2(c, k.crmbal, ab, al) * sb * wl + _t2(c, k.crmbma, 0.5, al) * be * KAPPA * wh
            + _t2(c, k.crmeb, qa, M) * be * KAPPA
            + (_t4(c, k.crmdeb, ab, dei, dn, al) * ei + _t4(c, k.crmdeb, ab, dey, dn, al) * eo) * sb
            + _t3(c, k.crmdnb, ab, dn, al) * sb * wl + _t2(c, k.crmbmdn, dn, 0.5) * be * KAPPA * wh
            + (_t4(c, k.crmdleb, dle, ab, dei, al) * (1.0 - eo4)
               + _t4(c, k.crmdleb, dle, ab, dey, al) * eo4) * sb * wl
            + (_t3(c, k.crmbdle, 0.5, dei, al) * (1.0 - eo5) + _t3(c, k.crmbdle, 0.5, dey, al) * eo5)
            * be * KAPPA * (dle / 27.0) * wh
            + _t2(c, k.crmblst, ldg, al) * be * KAPPA * ldg
            + (_t3(c, k.crmbdral, ab, dr, al) * wl + _t1(c, k.crmdrm, 0.5) * dr * KAPPA * wh)
            * _t2(c, k.crmedr, qa, M)
            + ((_t2(c, k.crmdaal, adai, al) * sai
                + (_t2(c, k.crmdal, dei, al) - _t2(c, k.crmdal, 0.0, al)) * dai * KAPPA) * wl
               + (_t3(c, k.crmmdaa, 0.5, adai, al) * sai
                  + (_t3(c, k.crmda, 0.5, dei, al) - _t3(c, k.crmda, 0.5, 0.0, al)) * dai * KAPPA)
               * wh) * ei * _t2(c, k.crmedai, qa, M)
            + _t1(c, k.crmdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei * wl
            + ((_t2(c, k.crmdaal, aday, al) * say
                + (_t2(c, k.crmdal, dey, al) - _t2(c, k.crmdal, 0.0, al)) * day * KAPPA) * wl
               + (_t3(c, k.crmmdaa, 0.5, aday, al) * say
                  + (_t3(c, k.crmda, 0.5, dey, al) - _t3(c, k.crmda, 0.5, 0.0, al)) * day * KAPPA)
               * wh) * eo * _t2(c, k.crmeday, qa, M)
            + _t1(c, k.crmdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo * wl
            + (_t2(c, k.crmdnaal, dn, al) * wl + _t2(c, k.crmdnaam, al, 0.5) * wh) * dna * KAPPA
            + (_t2(c, k.crmpal, dn, al) * wl + _t2(c, k.crmpam, al, 0.5) * wh) * pc
            * _t2(c, k.crmep, qa, M)
            + _t2(c, k.crmpba, ab, al) * pc * wl
            + (_t2(c, k.crmral, dn, al) * wl + _t2(c, k.crmram, al, 0.5) * wh) * rc
            + _t2(c, k.crmrba, ab, al) * rc * wl
            + rdem
        )
        sens = _t1(c, k.crmbdl, al) * wl + _t2(c, k.crmbdh, al, 0.5) * wh
    else:
        common = (
            (_t2(c, k.crmbma, M, al) + _t2(c, k.crmeb, qa, M)) * be * KAPPA
            + (_t4(c, k.crmdeb, ab, dei, dn, al) * ei + _t4(c, k.crmdeb, ab, dey, dn, al) * eo)
            * _t1(c, k.crmbkm, M) * sb
            + _t2(c, k.crmbmdn, dn, M) * be * KAPPA
            + (_t3(c, k.crmbdle, M, dei, al) * ei + _t3(c, k.crmbdle, M, dey, al) * eo)
            * be * KAPPA * (dle / 27.0)
            + _t2(c, k.crmblst, ldg, al) * be * KAPPA * ldg
            + _t1(c, k.crmdrm, M) * dr * KAPPA * _t2(c, k.crmedr, qa, M)
        )
        if M <= 1.4:
            ail = (
                (_t3(c, k.crmmdaa, M, adai, al) * sai
                 + (_t3(c, k.crmda, M, dei, al) - _t3(c, k.crmda, M, 0.0, al)) * dai * KAPPA)
                * ei * _t2(c, k.crmedai, qa, M)
                + (_t3(c, k.crmmdaa, M, aday, al) * say
                   + (_t3(c, k.crmda, M, dey, al) - _t3(c, k.crmda, M, 0.0, al)) * day * KAPPA)
                * eo * _t2(c, k.crmeday, qa, M)
            )
        else:
            ail = (
                _t3(c, k.crmda, M, dei, al) * dai * KAPPA * ei * _t2(c, k.crmedai, qa, M)
                + _t3(c, k.crmda, M, dey, al) * day * KAPPA * eo * _t2(c, k.crmeday, qa, M)
            )
        val = (
            common + ail
            + _t2(c, k.crmdnaam, al, M) * dna * KAPPA
            + _t2(c, k.crmpam, al, M) * pc * _t2(c, k.crmep, qa, M)
            + _t2(c, k.crmram, al, M) * rc
            + rdem
        )
        sens = _t2(c, k.crmbdh, al, M)
    out[4] = val
    out[13] = sens


@jit(nrt=False)
def _cyaw(c, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dn, dna, dle,
          dr, cai, pc, rc, ldg, out):
    """Yawing moment coefficient Cn (aerodynamic reference point), SPEC §4.6."""
    k = Tab
    eo = _t1(c, k.cymdayod, M)
    ei = 1.0 - eo
    if M <= 0.4:
        val = (
            _t1(c, k.cymzero, aa)
            + _t2(c, k.cymbal, ab, al) * sb + _t2(c, k.cymeb, qa, M) * be * KAPPA
            + (_t3(c, k.cymdeb, ab, dei, al) * ei + _t3(c, k.cymdeb, ab, dey, al) * eo) * sb
            + _t3(c, k.cymdnb, ab, dn, al) * sb
            + (_t4(c, k.cymdleb, dle, ab, dei, al) * ei + _t4(c, k.cymdleb, dle, ab, dey, al) * eo)
            * sb
            + _t2(c, k.cymbcai, cai, al) * be * KAPPA
            + _t2(c, k.cymblst, ldg, al) * be * KAPPA * ldg
            + _t3(c, k.cymbdral, be, dr, al) * _t2(c, k.cymedr, qa, M)
            + (_t2(c, k.cymdaal, adai, al) * sai
               + (_t2(c, k.cymdal, dei, al) - _t2(c, k.cymdal, 0.0, al)) * dai * KAPPA)
            * ei * _t2(c, k.cymedai, qa, M)
            + _t1(c, k.cymdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei
            + (_t2(c, k.cymdaal, aday, al) * say
               + (_t2(c, k.cymdal, dey, al) - _t2(c, k.cymdal, 0.0, al)) * day * KAPPA) * eo
            + _t2(c, k.cymeday, qa, M) * day * KAPPA
            + _t1(c, k.cymdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo
            + _t2(c, k.cymdnaal, dn, al) * dna * KAPPA
            + (_t2(c, k.cympal, dn, al) + _t2(c, k.cymep, qa, M)) * pc
            + _t2(c, k.cympba, ab, al) * pc
            + _t2(c, k.cymral, dn, al) * rc * _t2(c, k.cymer, M, qa)
            + _t2(c, k.cymrba, ab, al) * rc
        )
        sens = _t1(c, k.cymbdl, al)
    elif M < 0.5:
        wl = (0.5 - M) * 10.0
        wh = (M - 0.4) * 10.0
        eo4 = _t1(c, k.cymdayod, 0.4)
        eo5 = _t1(c, k.cymdayod, 0.5)
        val = (
            _t1(c, k.cymzero, aa) * wl
            + _t2(c, k.cymbal, ab, al) * sb * wl + _t3(c, k.cymmab, 0.5, al, ab) * sb * wh
            + _t2(c, k.cymeb, qa, M) * be * KAPPA
            + (_t3(c, k.cymdeb, ab, dei, al) * ei + _t3(c, k.cymdeb, ab, dey, al) * eo) * sb
            + _t3(c, k.cymdnb, ab, dn, al) * sb
            + (_t4(c, k.cymdleb, dle, ab, dei, al) * (1.0 - eo4)
               + _t4(c, k.cymdleb, dle, ab, dey, al) * eo4) * sb * wl
            + (_t3(c, k.cymbdle, 0.5, dei, al) * (1.0 - eo5) + _t3(c, k.cymbdle, 0.5, dey, al) * eo5)
            * be * KAPPA * (dle / 27.0) * wh
            + _t2(c, k.cymbcai, cai, al) * be * KAPPA
            + _t2(c, k.cymblst, ldg, al) * be * KAPPA * ldg
            + (_t3(c, k.cymbdral, be, dr, al) * wl + _t2(c, k.cymdram, al, 0.5) * dr * KAPPA * wh)
            * _t2(c, k.cymedr, qa, M)
            + ((_t2(c, k.cymdaal, adai, al) * sai
                + (_t2(c, k.cymdal, dei, al) - _t2(c, k.cymdal, 0.0, al)) * dai * KAPPA) * wl
               + (_t3(c, k.cymmdaa, 0.5, adai, al) * sai
                  + (_t3(c, k.cymda, 0.5, dei, al) - _t3(c, k.cymda, 0.5, 0.0, al)) * dai * KAPPA)
               * wh) * ei * _t2(c, k.cymedai, qa, M)
            + _t1(c, k.cymdabal, aa) * (adai / 30.0) * (ab / 20.0) * ei * wl
            + ((_t2(c, k.cymdaal, aday, al) * say
                + (_t2(c, k.cymdal, dey, al) - _t2(c, k.cymdal, 0.0, al)) * day * KAPPA) * wl
               + (_t3(c, k.cymmdaa, 0.5, aday, al) * say
                  + (_t3(c, k.cymda, 0.5, dey, al) - _t3(c, k.cymda, 0.5, 0.0, al)) * day * KAPPA)
               * wh) * eo
            + _t2(c, k.cymeday, qa, M) * day * KAPPA
            + _t1(c, k.cymdabal, aa) * (aday / 30.0) * (ab / 20.0) * eo * wl
            + (_t2(c, k.cymdnaal, dn, al) * wl + _t2(c, k.cymdnaam, al, 0.5) * wh) * dna * KAPPA
            + (_t2(c, k.cympal, dn, al) * wl + _t2(c, k.cympam, al, 0.5) * wh
               + _t2(c, k.cymep, qa, M)) * pc
            + _t2(c, k.cympba, ab, al) * pc * wl
            + (_t2(c, k.cymral, dn, al) * wl + _t3(c, k.cymram, dn, al, 0.5) * wh) * rc
            * _t2(c, k.cymer, M, qa)
            + _t2(c, k.cymrba, ab, al) * rc * wl
        )
        sens = _t1(c, k.cymbdl, al) * wl + _t2(c, k.cymbdh, al, 0.5) * wh
    else:
        common = (
            _t3(c, k.cymmab, M, al, ab) * sb + _t2(c, k.cymeb, qa, M) * be * KAPPA
            + (_t3(c, k.cymdeb, ab, dei, al) * ei + _t3(c, k.cymdeb, ab, dey, al) * eo)
            * _t1(c, k.cymbkm, M) * sb
            + _t3(c, k.cymdnb, ab, dn, al) * sb
            + (_t3(c, k.cymbdle, M, dei, al) * ei + _t3(c, k.cymbdle, M, dey, al) * eo)
            * be * KAPPA * (dle / 27.0)
            + _t2(c, k.cymbcai, cai, al) * be * KAPPA
            + _t2(c, k.cymblst, ldg, al) * be * KAPPA * ldg
            + _t2(c, k.cymdram, al, M) * dr * KAPPA * _t2(c, k.cymedr, qa, M)
        )
        if M <= 1.4:
            ail = (
                (_t3(c, k.cymmdaa, M, adai, al) * sai
                 + (_t3(c, k.cymda, M, dei, al) - _t3(c, k.cymda, M, 0.0, al)) * dai * KAPPA)
                * ei * _t2(c, k.cymedai, qa, M)
                + (_t3(c, k.cymmdaa, M, aday, al) * say
                   + (_t3(c, k.cymda, M, dey, al) - _t3(c, k.cymda, M, 0.0, al)) * day * KAPPA) * eo
                + _t2(c, k.cymeday, qa, M) * day * KAPPA
            )
        else:
            ail = (
                _t3(c, k.cymda, M, dei, al) * dai * KAPPA * ei * _t2(c, k.cymedai, qa, M)
                + (_t3(c, k.cymda, M, dey, al) * eo + _t2(c, k.cymeday, qa, M)) * day * KAPPA
            )
        val = (
            common + ail
            + _t2(c, k.cymdnaam, al, M) * dna * KAPPA
            + (_t2(c, k.cympam, al, M) + _t2(c, k.cymep, qa, M)) * pc
            + _t3(c, k.cymram, dn, al, M) * rc * _t2(c, k.cymer, M, qa)
        )
        sens = _t2(c, k.cymbdh, al, M)
    out[5] = val
    out[14] = sens


@jit(nrt=False)
def force_kernel(M, h, al, be, dei, dey, dai, day, dne, dna, dle, dr, pc, qc, rc, qa, cai, ldg,
                 out, cache):
    """CT and CN of :func:`buildup_kernel` alone (``out[0]``, ``out[1]`` and the CN lag
    sensitivities ``out[6:9]``; the rest of ``out`` untouched): the lift and drag."""
    aa = abs(al)
    ab = abs(be)
    de = (dei + dey) / 2.0
    out[0] = _ct(cache, M, h * 0.001, al, aa, ab, dei, dey, de, abs(dai), abs(day), dne, dle,
                 abs(dr), ldg)
    _cn(cache, M, qa, al, aa, ab, dei, dey, de, dne, dle, cai, qc, ldg, out)


@jit(nrt=False)
def buildup_kernel(M, h, al, be, dei, dey, dai, day, dne, dna, dle, dr, pc, qc, rc, qa,
                   cai, ldg, out, cache):
    """All six coefficients without their lagged terms, and the lagged-term sensitivities.

    Parameters
    ----------
    M, h : float
        Mach number, altitude [m].
    al, be : float
        α, β [deg].
    dei, dey, dai, day, dne, dna, dle, dr : float
        Surface combinations of SPEC §1.2 [deg] (symmetric/antisymmetric inner and outer
        elevons, symmetric/differential canard, leading-edge flap, rudder).
    pc, qc, rc : float
        Nondimensional body rates.
    qa : float
        Dynamic pressure ×1e-4 [1e4 Pa].
    cai : float
        Engine capture-air ratio.
    ldg : float
        Landing gear, 0 or 1.
    out : ndarray, shape (15,)
        Filled with the parts named in :data:`PART_NAMES`.
    cache : ndarray
        Table look-ups memoised in a cache of :func:`.tables.new_cache_kernel`, or an empty
        array (no cache). Evaluations at the same flight condition that differ in one surface
        deflection (the 15 of B by central differences) share one: every look-up whose
        arguments did not change is a cache hit, returning the value computed before
        (bit-identical results).
    """
    force_kernel(M, h, al, be, dei, dey, dai, day, dne, dna, dle, dr, pc, qc, rc, qa, cai, ldg,
                 out, cache)
    aa = abs(al)
    ab = abs(be)
    sb = _sign(be)
    de = (dei + dey) / 2.0
    adai = abs(dai)
    aday = abs(day)
    sai = _sign(dai)
    say = _sign(day)
    _cm(cache, M, qa, al, aa, ab, dei, dey, de, adai, aday, dne, dle, cai, qc, ldg, out)
    _cc(cache, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dne, dna, dle,
        dr, cai, pc, rc, ldg, out)
    _cl(cache, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dne, dna, dle,
        dr, pc, rc, ldg, out)
    _cyaw(cache, M, qa, al, aa, be, ab, sb, dei, dey, dai, day, adai, aday, sai, say, dne, dna, dle,
          dr, cai, pc, rc, ldg, out)


@jit(nrt=False)
def uncertainty_kernel(d, al, be, dei, dey, dai, day, dna, dr, pc, qc, rc, out):
    """Add ADMIRE's uncertainty terms (SPEC §4.7) to Cm, Cl and Cn in ``out`` (:data:`PART_NAMES`).

    Parameters
    ----------
    d : ndarray, shape (17,)
        The terms in the order of :data:`UNCERTAINTY_NAMES`.
    al, be, dei, dey, dai, day, dna, dr : float
        α, β and the surface combinations of SPEC §1.2 [deg].
    pc, qc, rc : float
        Nondimensional body rates.
    out : ndarray, shape (15,)
        Parts of :func:`buildup_kernel`; ``out[2]``, ``out[4]``, ``out[5]`` are updated.

    Notes
    -----
    As coded in ADMIRE, ``dCm_dne`` multiplies the symmetric *elevon* ``de``, not the canard
    ``dne`` (SPEC §4.7).
    Nothing is added when every term is zero (bit-identical nominal coefficients).
    """
    active = False
    for i in range(d.size):
        if d[i] != 0.0:
            active = True
    if not active:
        return
    de = (dei + dey) / 2.0
    out[2] += (d[0] * al * KAPPA + d[1] * qc + d[2] * de * KAPPA + d[3] * dey * KAPPA
               + d[4] * dei * KAPPA)
    out[4] += (d[5] * be * KAPPA + d[6] * pc + d[7] * rc + d[8] * day * KAPPA
               + d[9] * dai * KAPPA + d[10] * dr * KAPPA)
    out[5] += (d[11] + d[12] * be * KAPPA + d[13] * pc + d[14] * rc + d[15] * dna * KAPPA
               + d[16] * dr * KAPPA)
