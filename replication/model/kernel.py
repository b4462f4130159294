"""The compiled training kernel: Eqs. (1)-(5) per row, compiled with numba (engine ``"fast"``).

One *row* is one seed of one reading (a :class:`~replication.model.training.TrainingJob`).  The
kernel (:func:`run_rows`) runs a segment of a block of steps for the rows it claims (the driver
calls it in parallel threads sharing one counter); each row runs its steps in order, exactly as
:func:`replication.model.training.train`'s numpy loop does for that seed (the five stages of a
step are listed in the notes below).  It performs the numpy engine's IEEE operations in the numpy engine's order, without fast-math,
except four that differ in their last bits (the hidden layer's and the softmax's ``exp``, the
Q-values' sums, the softmax's arguments); the notes below say which and why that is safe, and
``tests/test_kernel.py`` checks it.
"""

# Notes:
# 1. (Exp. 2) the walking network's hidden layer (Eq. 1), Q-values, softmax choice (Eq. 2) of the
#    steps ``n``; the reach input is the pre-walk estimate's unit or the post-walk one;
# 2. the reach network's hidden layer, Q-values and choice ``k`` at the reach schedule's time;
# 3. the hand error of the body (analytic: ``|min(target, arm) + noise - (d - walk(n))|``;
#    measured: the palm point looked up by command index, interpolated in the ball's lateral offset
#    across the body's lateral grid), in bins, rounded if ``binned``;
# 4. Eq. (3) in the row's reading, Eqs. (4)-(5) for the chosen reach output;
# 5. (Exp. 2) the walking reward (steps needed, or the shared reach reward) and its update.
#
# The driver (:mod:`.rows`) does everything that can be done for a whole chunk at once (the
# uniforms, distances, first estimates and their units, the ball's lateral offsets and their grid
# weights, steps needed, the analytic body's normals, post-walk units for every walk action) in
# numpy, with the same functions the numpy engine uses, so the kernel consumes the same numbers.
# Per-row parameters (schedules, rewards, error mode, reach input, walk reward, body) come from
# per-job tables indexed by the row's job.
#
# Identity with the numpy engine: the rewards, errors and updates are the same IEEE operations in
# the numpy engine's order, without fast-math.  Four operations differ in their last bits: the
# hidden layer's ``exp`` (scipy's ``expit`` calls the C library's; here :func:`_exp`, within about
# an ulp, straight-line arithmetic with fused multiply-adds that LLVM vectorises: twenty scalar
# library calls per network and step cost more than the rest of the hidden layer), so the hidden
# activities y; the Q-values (numpy's matmul calls BLAS, which blocks and fuses the 20-term sums;
# here they are summed in order: the two differ by a few ulp of the sum of |w y|, more relative to
# z where the terms cancel); the softmax's arguments (z * (1 / tau) here, z / tau there, an ulp or
# two apart: an absolute difference of ~|z / tau| 1e-16, up to ~1e-14 near the temperature
# floor); and the softmax's ``exp`` (numpy's: on a machine without AVX-512 the C library's, with
# it numpy's own SIMD exp; :func:`_exp` here).  Why that is safe: a sampled action changes only if
# its uniform falls within ~1e-14 of a cumulative-probability edge (no action differs in any of
# ``tests/test_kernel.py``'s runs), and the updates (Eqs. 4-5) then differ in their last bits, so
# the weights agree to ~1e-15 of their scale (see ``tests/test_kernel.py``).
from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

# Columns of the per-job float table ``fpar``.
F_TAU0, F_NU_TAU, F_FLOOR, F_LR0, F_NU_LR, F_RADIUS, F_BIN = range(7)  # reach network
W_TAU0, W_NU_TAU, W_FLOOR, W_LR0, W_NU_LR, W_RADIUS, W_BIN, W_OFFSET = range(7, 15)  # walk network
F_ARM, F_BELOW = 15, 16  # analytic body's reach limit; measured body's ball depth below the shoulder
N_FPAR = 17
# Columns of the per-job integer table ``ipar``.
I_READING, I_WREADING, I_BINNED, I_POST_WALK, I_WALK_REWARD, I_BODY_KIND, I_BODY, I_T0, I_NLAT = range(9)
N_IPAR = 9
BODY_ANALYTIC, BODY_MEASURED = 0, 1
READINGS = {"as_printed": 0, "as_described": 1, "exact_hit": 2}

@intrinsic
def _as_float(typingctx, i):
    """The float64 whose bits are the int64 ``i`` (a bit cast: numpy's ``view`` for one number)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return types.float64(types.int64), codegen


@intrinsic
def _as_int(typingctx, x):
    """The int64 whose bits are the float64 ``x``."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return types.int64(types.float64), codegen


# exp(x) = 2^i exp(r), i = round(x / ln 2), r = x - i ln 2 (Cody-Waite: ln 2 = hi + lo, hi to 21
# bits so that i * hi is exact), |r| <= ln2 / 2, and exp(r) by its Taylor polynomial of degree 13
# (the remainder r^14 / 14! < 5e-18 of it).  No table: a table look-up (a gather) keeps LLVM from
# vectorising the loop on AVX2.
def _exp_constants():
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 50
        ln2 = Decimal(2).ln()
        bits = np.array([float(ln2)]).view(np.int64) & ~np.int64((1 << 32) - 1)  # low 32 bits cleared
        hi = float(bits.view(np.float64)[0])
        lo = float(ln2 - Decimal(hi))
        inv_fact = [float(1 / Decimal(math.factorial(i))) for i in range(14)]
        return hi, lo, float(1 / ln2), inv_fact


_LN2_HI, _LN2_LO, _INV_LN2, _INV_FACT = _exp_constants()
_C2, _C3, _C4, _C5, _C6, _C7, _C8, _C9, _C10, _C11, _C12, _C13 = _INV_FACT[2:]
_ROUND = 6755399441055744.0  # 1.5 * 2^52: x + _ROUND rounds x to an integer, held in its low bits
_ROUND_BITS = int(np.array([_ROUND]).view(np.int64)[0])


@njit(cache=True, error_model="numpy", fastmath={"contract"})
def _exp(x):
    """exp(x) within about one ulp of the exact value, as numpy's and the C library's exp
    (measured over 4e6 arguments in [-708, 10] against extended precision: at most 1.02 ulp; the
    three differ in the last bit for some arguments), in straight-line arithmetic that LLVM
    vectorises in the loops it is inlined into.  Arguments are clamped to [-708, 708]: below,
    exp(-708) ~ 3e-308 instead of a subnormal or 0 (added to a softmax sum that holds exp(0) = 1
    it is lost either way; in the hidden layer 1 / (1 + 3e-308) = 1); above, 3e307 instead of
    1e308 to infinity (1 / (1 + exp) = 3e-308 instead of ~0; weights of 708 are far beyond any
    the training reaches).  NaN gives NaN, as the C library's exp does.

    ``fastmath={'contract'}``: the multiply-adds are fused (one rounding each) where the CPU has
    FMA (AVX2 + FMA here), so a CPU without FMA gives other last bits, as numpy's SIMD exp and
    BLAS already do.  The polynomial in Estrin's scheme: a shorter chain of dependent operations
    than Horner's, which bounds loops this short."""
    x = -708.0 if x < -708.0 else x  # written so that NaN passes through (and gives NaN)
    x = 708.0 if x > 708.0 else x
    kb = x * _INV_LN2 + _ROUND  # i in the low bits
    kf = kb - _ROUND
    r = (x - kf * _LN2_HI) - kf * _LN2_LO
    r2 = r * r
    r4 = r2 * r2
    q0 = _C2 + _C3 * r
    q1 = _C4 + _C5 * r
    q2 = _C6 + _C7 * r
    q3 = _C8 + _C9 * r
    q4 = _C10 + _C11 * r
    q5 = _C12 + _C13 * r
    q = (q0 + q1 * r2) + (q2 + q3 * r2) * r4 + (q4 + q5 * r2) * (r4 * r4)
    scale = _as_float((_as_int(kb) - _ROUND_BITS + 1023) << 52)  # 2^i
    return (1.0 + (r + r2 * q)) * scale


@intrinsic
def _claim(typingctx, counter):
    """counter[0] += 1 atomically (LLVM ``atomicrmw add``); returns the value before: each call,
    in whichever thread, gets a different number."""
    sig = types.int64(counter)

    def codegen(context, builder, signature, args):
        ary = context.make_array(signature.args[0])(context, builder, args[0])
        return builder.atomic_rmw("add", ary.data, context.get_constant(types.int64, 1), "seq_cst")

    return sig, codegen


@njit(cache=True, error_model="numpy")
def _temperature(t, tau0, nu, floor):
    """policy.temperature: tau_0 (nu - t) / nu, floored (Python's max: the first unless floor > tau)."""
    tau = tau0 * (nu - t) / nu
    return floor if floor > tau else tau


@njit(cache=True, error_model="numpy")
def _learning_rate(t, lr0, nu):
    """policy.learning_rate: epsilon_0 / ceil(t / nu)."""
    return lr0 / math.ceil(t / nu)


@njit(cache=True, error_model="numpy")
def _reward(e, radius, reading):
    """reward.reward for one error in bins (Eq. 3, three readings)."""
    d = abs(e)
    if reading == 0:  # as_printed: max(0, (rho - d)^2)
        x = (radius - d) * (radius - d)
        return 0.0 if x < 0.0 else x
    if reading == 1:  # as_described: max(0, rho - d)^2
        m = radius - d
        if m < 0.0:
            m = 0.0
        return m * m
    return 1.0 if d < 0.5 else 0.0  # exact_hit


@njit(cache=True, error_model="numpy")
def _hidden(v, unit, y):
    """Eq. (1) for the active unit: y_j = 1 / (1 + exp(-v_unit,j)) (scipy's expit), with the
    vectorised :func:`_exp` (within an ulp of the C library's exp that expit calls)."""
    for j in range(y.shape[0]):
        y[j] = 1.0 / (1.0 + _exp(-v[unit, j]))


@njit(cache=True, error_model="numpy")
def _q_values(w, y, z):
    """z_k = sum_j w_jk y_j, summed in j order (w is (H, K): the inner loop runs along k).

    Four terms per pass over z: z_k = (((z_k + w_jk y_j) + w_j+1,k y_j+1) + ...) is the same
    sequence of roundings as one term per pass, with a quarter of z's loads and stores."""
    K = z.shape[0]
    H = y.shape[0]
    for k in range(K):
        z[k] = 0.0
    j = 0
    while j + 4 <= H:
        y0 = y[j]
        y1 = y[j + 1]
        y2 = y[j + 2]
        y3 = y[j + 3]
        w0 = w[j]
        w1 = w[j + 1]
        w2 = w[j + 2]
        w3 = w[j + 3]
        for k in range(K):
            z[k] = (((z[k] + w0[k] * y0) + w1[k] * y1) + w2[k] * y2) + w3[k] * y3
        j += 4
    while j < H:
        y0 = y[j]
        w0 = w[j]
        for k in range(K):
            z[k] = z[k] + w0[k] * y0
        j += 1


@njit(cache=True, error_model="numpy")
def _sample(z, tau, u, buf):
    """policy.sample_actions for one row: inverse-CDF draw on exp(z / tau - max(z / tau)).

    z / tau is computed as z * (1 / tau) (a multiplication instead of a division per action: the
    two differ by at most an ulp).  max(z * s) is taken as max(z) * s: multiplication by s > 0 is
    monotone in IEEE arithmetic, so the two are the same number (and a max does not depend on the
    order it is taken in)."""
    K = z.shape[0]
    m0 = z[0]
    m1 = z[0]
    m2 = z[0]
    m3 = z[0]
    k = 1
    while k + 4 <= K:
        m0 = max(m0, z[k])
        m1 = max(m1, z[k + 1])
        m2 = max(m2, z[k + 2])
        m3 = max(m3, z[k + 3])
        k += 4
    for i in range(k, K):
        m0 = max(m0, z[i])
    s = 1.0 / tau
    m = max(max(m0, m1), max(m2, m3)) * s
    for k in range(K):
        buf[k] = _exp(z[k] * s - m)
    c = 0.0
    for k in range(K):  # cumulative sums in order, as numpy's cumsum
        c = c + buf[k]
        buf[k] = c
    thr = u * c
    n = 0
    for k in range(K):  # count those below the threshold, as numpy's (c < thr).sum() (no branch)
        n += buf[k] < thr
    return n if n < K - 1 else K - 1


@njit(cache=True, error_model="numpy")
def _update(v, w, unit, y, z, k, r, lr):
    """network.QNetwork.update for one row: Eqs. (4)-(5), both from the weights at time t."""
    delta = lr * (r - z[k])
    for j in range(y.shape[0]):
        wk = w[j, k]
        w[j, k] = wk + delta * y[j]
        v[unit, j] = v[unit, j] + delta * wk * y[j] * (1.0 - y[j])


@njit(cache=True, nogil=True, error_model="numpy")
def run_rows(counter, n_rows, c_lo, c_hi, t_chunk, has_walk, row_job, rv, rw, wv, ww,
             unit0, dist, u, noise, needed, unit_post, lat_y, lat_pos, lat_f,
             fpar, ipar, reach_val, walk_steps, walk_cm, walk_idx, palm, sums):
    """Train rows for the block's steps ``c_lo <= c < c_hi`` (step time t = t_chunk + c + 1),
    one row at a time, each claimed from ``counter`` (int64 (1,), see :func:`_claim`) until all
    ``n_rows`` are claimed.  Rows are independent: the driver calls this in several threads at
    once on one counter (the GIL is released), so each row is trained once, by whichever thread
    comes free first, with the same result; no thread needs the GIL between rows.

    Shapes (R rows, C chunk steps, K / Kw actions, H / Hw hidden units, J jobs):
    ``rv`` (R, n_in, H), ``rw`` (R, H, K), ``wv``/``ww`` likewise for the walking net (ignored
    unless ``has_walk``); ``unit0``, ``dist``, ``noise``, ``needed`` (R, C); ``u`` (R, C, draws)
    the chunk's uniforms (column 2 the reach action's, 4 the walk action's); ``unit_post``
    (R, C, Kw); ``fpar`` (J, N_FPAR), ``ipar`` (J, N_IPAR);
    ``reach_val`` (J, K) reach actions (cm); ``walk_steps``/``walk_cm``/``walk_idx`` (J, Kw):
    steps, advance (cm) and measured-table index of each walk action; ``palm`` (B, n_steps, K, L, 3)
    the measured bodies' palm tables over their lateral grids; ``lat_y``, ``lat_pos``, ``lat_f``
    (R, C) the ball's lateral offset and where it falls in the row's lateral grid; ``sums`` (R, 4) the chunk's running sums of reach reward,
    reach error, walk reward and walk hits (updated in place, as are the weights).
    """
    H = rv.shape[2]
    K = rw.shape[2]
    Hw = wv.shape[2]
    Kw = ww.shape[2]
    y = np.empty(H)  # work arrays, shared by the rows in turn
    z = np.empty(K)
    buf = np.empty(K)
    yw = np.empty(Hw)
    zw = np.empty(Kw)
    bufw = np.empty(Kw)
    while True:
        r = _claim(counter)
        if r >= n_rows:
            return
        j = row_job[r]
        tau0, nu_tau, floor = fpar[j, F_TAU0], fpar[j, F_NU_TAU], fpar[j, F_FLOOR]
        lr0, nu_lr, radius, bin_r = fpar[j, F_LR0], fpar[j, F_NU_LR], fpar[j, F_RADIUS], fpar[j, F_BIN]
        wtau0, wnu_tau, wfloor = fpar[j, W_TAU0], fpar[j, W_NU_TAU], fpar[j, W_FLOOR]
        wlr0, wnu_lr, wradius, wbin = fpar[j, W_LR0], fpar[j, W_NU_LR], fpar[j, W_RADIUS], fpar[j, W_BIN]
        woffset, arm, below = fpar[j, W_OFFSET], fpar[j, F_ARM], fpar[j, F_BELOW]
        reading, wreading, binned = ipar[j, I_READING], ipar[j, I_WREADING], ipar[j, I_BINNED]
        post_walk, walk_reward_mode = ipar[j, I_POST_WALK], ipar[j, I_WALK_REWARD]
        kind, b, t0, nlat = ipar[j, I_BODY_KIND], ipar[j, I_BODY], ipar[j, I_T0], ipar[j, I_NLAT]
        v_r = rv[r]
        w_r = rw[r]
        v_w = wv[r]
        w_w = ww[r]
        for c in range(c_lo, c_hi):
            t = t_chunk + c + 1
            u0 = unit0[r, c]
            n = 0
            wcm = 0.0
            widx = 0
            ur = u0
            tw_lr = 0.0
            if has_walk:
                tw_tau = _temperature(t, wtau0, wnu_tau, wfloor)
                tw_lr = _learning_rate(t, wlr0, wnu_lr)
                _hidden(v_w, u0, yw)
                _q_values(w_w, yw, zw)
                n = _sample(zw, tw_tau, u[r, c, 4], bufw)
                if post_walk == 1:
                    ur = unit_post[r, c, n]
                wcm = walk_cm[j, n]
                widx = walk_idx[j, n]
            tr_t = t0 + t
            _hidden(v_r, ur, y)
            _q_values(w_r, y, z)
            k = _sample(z, _temperature(tr_t, tau0, nu_tau, floor), u[r, c, 2], buf)
            dd = dist[r, c]
            if kind == BODY_ANALYTIC:
                tgt = reach_val[j, k]
                p = arm if arm < tgt else tgt  # np.minimum(target, arm)
                p = p + noise[r, c]
                err_cm = abs(p - (dd - wcm))
            else:  # |palm(n, k, y) - (d, y, -below)|, the palm interpolated in y (bodies.palm_to_ball_cm)
                if nlat == 1:
                    p0 = palm[b, widx, k, 0, 0]
                    p1 = palm[b, widx, k, 0, 1]
                    p2 = palm[b, widx, k, 0, 2]
                else:
                    lp = lat_pos[r, c]
                    f = lat_f[r, c]
                    g = 1.0 - f
                    p0 = g * palm[b, widx, k, lp, 0] + f * palm[b, widx, k, lp + 1, 0]
                    p1 = g * palm[b, widx, k, lp, 1] + f * palm[b, widx, k, lp + 1, 1]
                    p2 = g * palm[b, widx, k, lp, 2] + f * palm[b, widx, k, lp + 1, 2]
                e0 = p0 - dd
                e1 = p1 - lat_y[r, c]
                e2 = p2 + below
                err_cm = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)
            err = err_cm / bin_r
            if binned == 1:
                err = np.rint(err)
            rew = _reward(err, radius, reading)
            _update(v_r, w_r, ur, y, z, k, rew, _learning_rate(tr_t, lr0, nu_lr))
            sums[r, 0] += rew
            sums[r, 1] += err_cm
            if has_walk:
                need = needed[r, c]
                if walk_reward_mode == 0:
                    rw_ = _reward(abs(walk_steps[j, n] - need) / wbin, wradius, wreading)
                else:
                    rw_ = rew
                _update(v_w, w_w, u0, yw, zw, n, rw_, tw_lr)
                sums[r, 2] += rw_
                if n == need - woffset:
                    sums[r, 3] += 1.0
