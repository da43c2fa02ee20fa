"""The flight control system of thesis ch. 11 as an explicit discrete-time system at T = 0.02 s.

``Controller(config).step(state, x, delta, r) -> (state', u, throttle)`` is one sample of
Fig. 11.1: integral control (§11.1.3), the control laws (§11.1.1: (11.1)–(11.2) and (2.12), or
(4.48)–(4.49)), the model B and C_M about δ0 (7.14), ṽ (7.15), the box (7.7), u_s = S ṽ (9.9),
dynamic allocation (9.1) by Lemma 9.1 and WLS/SLS (:mod:`.allocate`), and the internal actuator
model. It is a pure function of its arguments (the state is copied), so the closed loop can be
linearised by finite differences with the working set frozen (:meth:`Controller.step` with
``frozen=True`` keeps ``state.W`` and reuses it as the active set).

Controller state (:class:`ControllerState`)
-------------------------------------------
``z`` (22,) continuous part, float64:

====== ====================================================================================
z[0:3] integrators ∫(y_nom − y) of (p_w, α, β), or of (γ, –, –) in flight-path mode
z[3:8] reference models (11.3): p_w,nom, α_nom, α̇_nom, β_nom, β̇_nom; flight-path mode: the
       three states (Δα, Δq, Δγ) of the linearised nominal γ loop (z[6:8] unused)
z[8:15] internal actuator model: estimated surface positions δ̂ of the seven surfaces [rad]
z[15:22] previous surface command u(t − T) [rad]
====== ====================================================================================

``W`` (n,) int8: the allocator's working set (one entry per ganged variable), ``k``: sample
index (t = kT), ``notified``/``fixed_pos``: surfaces the allocator has been told are failed and
where they are held (set from the measured δ at the notification sample).

Plant state: the airframe state x (12, :mod:`flightopt.aircraft.eom`) and the measured surface
positions δ (8); commands r (3,): (p_w, α, β) [rad/s, rad, rad] for the manoeuvring laws or
(γ, 0, 0) for the flight-path law.
"""

from dataclasses import dataclass, field, replace

import numpy as np

from .._validate import as_vector
from ..exceptions import InvalidValueError
from . import _kernels
from .allocate import Allocator

__all__ = ["FcsConfig", "ControllerState", "Controller", "StepInfo", "N_Z", "MODES", "N_DIAG"]

N_Z = _kernels.N_Z
MODES = ("manoeuvre", "path")
_N_FP = 39
_DIAG = ("gamma", "qbar", "mach", "CL_ref", "a1", "a2", "a3", "v_l", "v_m", "v_n",
         "rbar0", "rbar1", "rbar2", "ynom0", "ynom1", "ynom2", "y0", "y1", "y2", "limits_ok",
         "allocation_error")
N_DIAG = len(_DIAG)


@dataclass(frozen=True)
class FcsConfig:
    """Every constant of the FCS (built by :func:`flightopt.fcs.fly` from its options).

    Attributes
    ----------
    mode : {"manoeuvre", "path"}
    fp : ndarray, shape (39,)
        Packed scalars for the compiled step (layout in :func:`.controller.pack_scalars`).
    gains : ndarray, shape (5,)
        (k_p, k_q, k_α, k_r, k_β) (manoeuvring mode).
    prm, geo : ndarray
        ``Parameters.vector()`` / ``.geometry()`` of the model the FCS believes.
    ganging : ndarray, shape (7, n)
        0/1 matrix G: u = G u_z (each surface in exactly one column).
    w1sq, w2sq : ndarray, shape (7,)
        Squared diagonals of W1 and W2 of (9.1).
    wv : ndarray, shape (3,)
        Diagonal of W_v.
    fixed0 : ndarray of bool, shape (7,)
        Surfaces held at 0 in u_s (9.9): the canards.
    solver : {"wls", "sls"}
    imax : int
    throttle : tuple
        (tss at trim, V_ref [m/s], k_V [1/(m/s)]): tss = tss0 + k_V (V_ref − V) in flight-path
        mode, tss0 held in manoeuvring mode.
    failed : tuple of (int, float or None)
        Surfaces of which the allocator is notified at ``notify_at``, with the position to hold
        (None: the measured δ at notification).
    notify_at : float or None
        Notification time [s].
    """

    mode: str
    fp: np.ndarray
    gains: np.ndarray
    prm: np.ndarray
    geo: np.ndarray
    ganging: np.ndarray
    w1sq: np.ndarray
    w2sq: np.ndarray
    wv: np.ndarray
    fixed0: np.ndarray
    solver: str = "wls"
    imax: int = 100
    throttle: tuple = (0.5, 100.0, 0.0)
    failed: tuple = ()
    notify_at: float | None = None

    @property
    def T(self):
        """Sample time [s]."""
        return float(self.fp[0])

    @property
    def n(self):
        """Number of allocation variables (ganged surfaces)."""
        return self.ganging.shape[1]


@dataclass(frozen=True)
class ControllerState:
    """State of the FCS between samples (see the module docstring)."""

    z: np.ndarray
    W: np.ndarray
    k: int = 0
    notified: np.ndarray = field(default_factory=lambda: np.zeros(7, np.bool_))
    fixed_pos: np.ndarray = field(default_factory=lambda: np.zeros(7))

    def copy(self):
        """A deep copy."""
        return ControllerState(self.z.copy(), self.W.copy(), self.k, self.notified.copy(),
                               self.fixed_pos.copy())


@dataclass(frozen=True)
class StepInfo:
    """Diagnostics of one :meth:`Controller.step` (read-only by convention).

    Attributes
    ----------
    values : ndarray, shape (21,)
        γ (8.5), q̄, Mach, C_L(ᾱ), (a1, a2, a3), v, r̄, y_nom, y, limits-defined flag, and the
        allocation error ‖I⁻¹ q̄ S diag(b, c̄, b)(B u − ṽ)‖ [rad/s²]
        (:func:`._kernels.allocation_error`).
    optimal : bool
    iterations : int
    u_s : none
    """

    values: np.ndarray
    optimal: bool
    iterations: int

    def __getitem__(self, name):
        return float(self.values[_DIAG.index(name)])


def pack_scalars(*, T, k_I, dle, cai, step, central, coupling, efficiency, gamma0, targets,
                 alpha0, path_gains, delta0_fixed, us_mode, gamma_trim, path_model):
    """The packed scalar vector ``fp`` of :func:`._kernels.prepare_kernel`.

    ``targets`` = (τ_roll, ζ_sp, ω_sp, ζ_dr, ω_dr); ``path_gains`` = (k1, k2, k3);
    ``path_model`` = (Ad (3, 3), Bd (3,), C (3,)) of the discrete γ reference model.
    """
    fp = np.zeros(_N_FP)
    fp[:9] = (T, k_I, dle, cai, step, float(central), float(coupling), efficiency, gamma0)
    fp[9:14] = targets
    fp[14] = alpha0
    fp[15:18] = path_gains
    fp[18] = float(delta0_fixed)
    fp[19] = float(us_mode)
    fp[20] = gamma_trim
    Ad, Bd, C = path_model
    fp[21:24] = Bd
    fp[27:30] = C
    fp[30:39] = np.asarray(Ad).ravel()
    return fp


class Controller:
    """One FCS (Fig. 11.1) with its constants fixed; :meth:`step` is one sample at T."""

    def __init__(self, config):
        if not isinstance(config, FcsConfig):
            raise InvalidValueError("config must be an FcsConfig")
        self.config = config
        n = config.n
        self._mode = MODES.index(config.mode)
        self._Bz = np.empty((3, n))
        self._vt = np.empty(3)
        self._lo = np.empty(n)
        self._hi = np.empty(n)
        self._wz = np.empty(n)
        self._udz = np.empty(n)
        self._u0z = np.empty(n)
        w = np.sqrt(config.ganging.T @ (config.w1sq + config.w2sq))
        self._alloc = Allocator(config.solver, config.wv, w, config.fp[8], config.imax)
        self._failed = np.array([i for i, _ in config.failed], np.int64)
        self._failed_pos = np.array([np.nan if p is None else p for _, p in config.failed])
        self._notify_at = (_kernels.NO_FAILURE if config.notify_at is None or not config.failed
                           else float(config.notify_at))
        self._throttle = np.array(config.throttle, float)

    def initial_state(self, x, delta, r):
        """The state at trim: reference models at y(0), integrators 0, δ̂ = u(t−T) = δ.

        Parameters
        ----------
        x : array_like, shape (12,)
        delta : array_like, shape (8,) or (7,)
            Surface positions at trim [rad].
        r : array_like, shape (3,)
            Commands at t = 0 (sets the reference models' initial outputs).
        """
        x = as_vector(x, "x", 12)
        d = np.asarray(delta, float)[:7]
        z = np.zeros(N_Z)
        if self._mode == 0:
            pw = _kernels.wind_rates(x)[0]
            z[3:8] = (pw, x[1], 0.0, x[2], 0.0)
        z[8:15] = d
        z[15:22] = d
        return ControllerState(z, np.zeros(self.config.n, np.int8))

    def step(self, state, x, delta, r, *, frozen=False):
        """One FCS sample.

        Parameters
        ----------
        state : ControllerState
            State at t_k = kT (not modified).
        x : ndarray, shape (12,)
            Airframe state at t_k.
        delta : ndarray, shape (8,)
            Measured surface positions at t_k [rad] (used only when the allocator is notified
            of a failure, to hold the failed surface where it is).
        r : ndarray, shape (3,)
            Commands (p_w, α, β) or (γ, 0, 0).
        frozen : bool
            Keep ``state.W`` as the working set and do no active-set iteration (solve the
            equality-constrained problem of that working set once): for linearisation.

        Returns
        -------
        state : ControllerState
            State at t_{k+1}.
        u : ndarray, shape (7,)
            Surface commands [rad], thesis order (drc, dlc, droe, drie, dlie, dloe, dr).
        throttle : float
            Throttle command (0...1).
        info : StepInfo
        """
        new = state.copy()
        u = np.empty(7)
        diag = np.empty(N_DIAG)
        W, optimal, its, tss = self.advance(new.z, state.W, state.k, new.notified, new.fixed_pos,
                                            x, delta, r, u, diag, frozen)
        new = replace(new, W=state.W.copy() if frozen else W, k=state.k + 1)
        return new, u, tss, StepInfo(diag, bool(optimal), its)

    def advance(self, z, W0, k, notified, fixed_pos, x, delta, r, u, diag, frozen=False):
        """:meth:`step` in place, for the simulation loop: advances ``z`` (and ``notified``,
        ``fixed_pos``) of the state at sample ``k`` with working set ``W0``, writes the surface
        commands into ``u`` (7,) and the diagnostics into ``diag`` (:data:`N_DIAG`,).

        Returns
        -------
        W : ndarray of int8
            The new working set.
        optimal : bool
        iterations : int
        throttle : float
        """
        cfg = self.config
        if not _kernels.sample_start_kernel(
                k, z, x, delta, r, self._mode, cfg.fp, cfg.gains, cfg.prm, cfg.geo, cfg.ganging,
                cfg.w1sq, cfg.w2sq, cfg.fixed0, fixed_pos, notified, self._failed,
                self._failed_pos, self._notify_at, self._Bz, self._vt, self._lo, self._hi,
                self._wz, self._udz, self._u0z, diag):
            raise InvalidValueError(f"Mach {diag[2]:.3g} is outside ADMIRE's actuator tables")
        uz, W, optimal, its, diag[0] = self._alloc(self._Bz, self._vt, self._lo, self._hi,
                                                   self._udz, self._u0z, W0, frozen)
        diag[20] = _kernels.finish_kernel(z, uz, cfg.ganging, notified, fixed_pos, cfg.T,
                                          diag[2], self._Bz, self._vt, diag[1], cfg.geo, cfg.prm,
                                          u)
        return W, optimal, its, _kernels.throttle_kernel(self._mode, self._throttle, x[0])

    def fly(self, state, plant, R):
        """The closed loop of :func:`flightopt.fcs.fly`: FCS samples k = 0, 1, ... with the
        commands ``R[k]`` and the plant run ``plant`` (:class:`flightopt.aircraft.simulate.
        PlantRun`, sampled every T), compiled except the allocator (:mod:`.allocate`): per sample
        one allocator update and solve and one :func:`._kernels.closed_loop_kernel` (the end of
        the sample, the plant over it, the start of the next).

        Parameters
        ----------
        state : ControllerState
            State at sample 0 (its arrays are advanced in place).
        plant : PlantRun
            Advanced in place.
        R : ndarray, shape (N, 3)
            Commands per sample.

        Returns
        -------
        samples : int
            Samples flown (< N when the plant stopped).
        steps, status : int
            RK4 steps done and the plant status, for :meth:`PlantRun.result`.
        u : ndarray, shape (N, 7)
        diag : ndarray, shape (N, N_DIAG)
            Surface commands and diagnostics per sample (as :meth:`advance`; γ not recorded).
        optimal : ndarray of bool, shape (N,)
        iterations : ndarray of int, shape (N,)
        """
        cfg = self.config
        n = R.shape[0]
        rec_u = np.zeros((n, 7))
        rec_diag = np.zeros((n, N_DIAG))
        rec_opt = np.ones(n, np.bool_)
        rec_it = np.zeros(n, np.int64)
        cmd = plant.initial.copy()  # (u, δ_le, throttle)
        z, notified, fixed_pos, W = state.z, state.notified, state.fixed_pos, state.W
        fcs = (z, self._mode, cfg.fp, cfg.gains, cfg.prm, cfg.geo, cfg.ganging, cfg.w1sq,
               cfg.w2sq, cfg.fixed0, fixed_pos, notified, self._failed, self._failed_pos,
               self._notify_at)
        work = (self._Bz, self._vt, self._lo, self._hi, self._wz, self._udz, self._u0z)
        x = plant.z
        more = int(_kernels.sample_start_kernel(0, z, x[:12], x[12:20], R[0], *fcs[1:], *work,
                                                rec_diag[0]))
        solver = self._alloc.solver(self._Bz)
        update, solve = solver.update, solver.solve
        Bz, vt, lo, hi, _, udz, u0z = work
        loop = _kernels.closed_loop_kernel
        args = (*fcs, self._throttle, R, *work, rec_u, rec_diag, rec_opt, rec_it, cmd,
                *plant.args)
        k = done = status = 0
        while more > 0:
            update(Bz, udz)
            sol = solve(vt, lo, hi, u0z, W)
            W = sol.W
            done, status, more = loop(k, sol.u, sol.iterations, sol.optimal, *args, done)
            k += 1
        if more < 0:
            raise InvalidValueError(f"Mach {rec_diag[k, 2]:.3g} is outside ADMIRE's actuator "
                                    "tables")
        return k, done, status, rec_u, rec_diag, rec_opt, rec_it
