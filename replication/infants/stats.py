"""Descriptive and secondary statistics for the infant studies, each result computed, never typed.

The *primary* test of every claim is in :mod:`.claims_analysis` (per-infant, small-sample exact
or seeded Monte-Carlo tests).  This module holds the secondary, trial-level models:

* :func:`ml_mixed_logit` -- maximum-likelihood random-intercept logistic regression (adaptive
  Gauss-Hermite quadrature, :mod:`.glmm`), Wald intervals, with separation detected first;
* :func:`distance_form` -- linear vs categorical distance, likelihood-ratio test;
* GEE with the bias-reduced covariance and a t reference (:func:`.inference.gee_small_sample`);

plus the descriptive tables the chapters show.  Where a model cannot be fitted honestly
(separation, a failed Hessian) the result says so and gives no coefficient.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy import stats as sps

from .data import InfantData

WALKERS = ("walker_with_help", "independent_walker")


@dataclass
class Fit:
    name: str
    table: object  # pandas DataFrame: term, estimate, ci_low, ci_high, p
    converged: bool
    notes: list = field(default_factory=list)


def _frame(data: InfantData):
    df = data.to_frame()
    df["distance10"] = (df["distance_cm"] - 50.0) / 10.0  # centred at 50 cm, per 10 cm
    df["later"] = (df["trial_index"] > 0).astype(int)
    from .claims_analysis import unreachable_beyond_cm

    df["far"] = (df["distance_cm"] > unreachable_beyond_cm()).astype(int)
    return df


def _run(fn, name):
    """Call a model fit, capturing warnings so that they are reported, not printed."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            out = fn()
            err = None
        except Exception as exc:  # noqa: BLE001 - a failed fit is a result to report
            out, err = None, f"{type(exc).__name__}: {exc}"
    notes = sorted({f"{w.category.__name__}: {str(w.message).splitlines()[0]}" for w in caught})
    if err:
        notes.append(err)
    conv = err is None and not any("Convergence" in n or "converge" in n.lower() for n in notes)
    return out, conv, notes


def _table(terms, est, lo, hi, p):
    import pandas as pd

    return pd.DataFrame({"term": list(terms), "estimate": np.asarray(est, float),
                         "ci_low": np.asarray(lo, float), "ci_high": np.asarray(hi, float),
                         "p": np.asarray(p, float)})


def gee(formula: str, df, name: str) -> tuple[Fit, object]:
    import statsmodels.api as sm
    import statsmodels.formula.api as smf

    def fit():
        m = smf.gee(formula, groups="infant_id", data=df, family=sm.families.Binomial(),
                    cov_struct=sm.cov_struct.Exchangeable())
        return m.fit(cov_type="bias_reduced")  # small-sample (Mancl-DeRouen type) covariance

    res, conv, notes = _run(fit, name)
    if res is None:
        return Fit(name, None, False, notes), None
    ci = res.conf_int()
    tab = _table(res.params.index, res.params.values, ci[0].values, ci[1].values, res.pvalues.values)
    return Fit(name, tab, conv, notes), res


def per_infant_far_rate(data: InfantData, group_col: str) -> dict:
    """Per-infant percentage of reaches at far distances, by group: {group: array}."""
    df = _frame(data)
    far = df[df["far"] == 1]
    rates = far.groupby([group_col, "infant_id"])["reached"].mean() * 100
    return {g: rates.loc[g].to_numpy() for g in rates.index.get_level_values(0).unique()}


def compare_groups(a: np.ndarray, b: np.ndarray) -> dict:
    """Welch t (difference b - a with 95 % CI) and Mann-Whitney U on per-infant rates."""
    t = sps.ttest_ind(b, a, equal_var=False)
    ci = t.confidence_interval(0.95)
    u = sps.mannwhitneyu(b, a, alternative="two-sided")
    return {"mean_a": float(np.mean(a)), "mean_b": float(np.mean(b)),
            "difference": float(np.mean(b) - np.mean(a)), "ci_low": float(ci.low),
            "ci_high": float(ci.high), "welch_t": float(t.statistic), "welch_p": float(t.pvalue),
            "mann_whitney_u": float(u.statistic), "mann_whitney_p": float(u.pvalue),
            "n_a": int(len(a)), "n_b": int(len(b))}


def readable_term(term: str) -> str:
    """statsmodels/patsy term names in the paper's words."""
    import re

    t = term.replace("Intercept", "intercept")
    t = re.sub(r"C\(age_group, Treatment\('9m'\)\)\[T\.12m\]", "12 vs 9 months", t)
    t = re.sub(r"C\(walking_group, Treatment\('non_walker'\)\)\[T\.(\w+)\]",
               lambda m: m.group(1).replace("_", " ") + " vs non-walker", t)
    t = re.sub(r"C\(distance_cm\)\[T\.(\d+)(\.0)?\]", lambda m: f"distance {m.group(1)} cm vs nearest", t)
    t = t.replace("distance10", "distance (per 10 cm)").replace(":", " x ")
    return t


def ml_mixed_logit(df, rhs: str, name: str, n_nodes: int = 7, separation_by: str | None = None) -> Fit:
    """``reached ~ rhs + (1 | infant)`` by maximum likelihood (adaptive GHQ, Wald 95 % intervals).

    If a level of ``separation_by`` has all-0 or all-1 responses, the model is not fitted (its
    coefficient would diverge): the result says so and points to the permutation test.
    """
    import patsy

    from . import glmm, inference

    if separation_by is not None:
        sep = inference.separation(df["reached"].to_numpy(), df[separation_by].to_numpy())
        if sep:
            return Fit(name, None, False, [f"separation ({'; '.join(sep)}): the log-odds diverge; "
                                           "no coefficient is reported -- see the permutation test"])
    X = patsy.dmatrix(rhs, df, return_type="dataframe")
    f = glmm.fit_glmm(X.to_numpy(), df["reached"].to_numpy(float), df["infant_id"].to_numpy(),
                      names=list(X.columns), n_nodes=n_nodes)
    w = f.wald()
    tab = _table([readable_term(n) for n in w], [w[n][0] for n in w], [w[n][1] for n in w],
                 [w[n][2] for n in w], [w[n][3] for n in w])
    notes = list(f.notes) + [f"infant SD {f.sigma:.3f} (log-odds); {n_nodes}-node adaptive quadrature; "
                             "Wald intervals"]
    if np.any(np.abs(f.beta) > 10):
        notes.append("a coefficient exceeds 10 on the log-odds scale: quasi-separation, read it as unbounded")
    fit = Fit(name, tab, f.converged, notes)
    fit.loglik = f.loglik
    fit.n_params = len(f.beta) + 1
    return fit


def distance_form(df, group_rhs: str, n_nodes: int = 7) -> dict:
    """Is distance linear on the log-odds scale?  LRT of linear vs categorical distance (ML)."""
    lin = ml_mixed_logit(df, f"{group_rhs} + distance10", "linear distance", n_nodes)
    cat = ml_mixed_logit(df, f"{group_rhs} + C(distance_cm)", "categorical distance", n_nodes)
    if lin.table is None or cat.table is None or not (lin.converged and cat.converged):
        return {"lrt": None, "p": None, "df": None, "uses": "categorical",
                "note": "a fit failed; the per-infant primary tests do not model distance"}
    stat = max(0.0, 2 * (cat.loglik - lin.loglik))
    dfree = cat.n_params - lin.n_params
    p = float(sps.chi2.sf(stat, dfree))
    return {"lrt": stat, "df": dfree, "p": p, "uses": "categorical",
            "note": "the primary tests pool the unreachable distances per infant and need no distance "
                    "model; secondary models use categorical distance (no linearity assumed)"}


def gee_table(df, formula: str, name: str, g: dict | None = None, separation_by: str | None = None) -> Fit:
    """Secondary GEE (bias-reduced covariance, t reference, separation detected first) as a
    :class:`Fit` (``g``: an existing :func:`.inference.gee_small_sample` fit)."""
    from .inference import gee_small_sample

    g = g or gee_small_sample(formula, df, separation_by=separation_by)
    if g["table"] is None:
        return Fit(name, None, False, g["notes"])
    t = g["table"]
    tab = _table([readable_term(r["term"]) for r in t],
                 *[[np.nan if r[k] is None else r[k] for r in t] for k in ("estimate", "ci_low", "ci_high", "p")])
    return Fit(name + f" ({g['method']})", tab, not g["separated"], g["notes"])


def study1(data: InfantData) -> dict:
    """All Study 1 analyses: GEE, mixed model, per-age comparison, alignment, persistence."""
    df = _frame(data)
    far = df[df["far"] == 1]
    g_fit = gee_table(far, "reached ~ C(age_group, Treatment('9m')) + C(distance_cm)",
                      "GEE: far reaching ~ age + distance", separation_by="age_group")
    m_fit = ml_mixed_logit(far, "C(age_group, Treatment('9m')) + C(distance_cm)",
                           "ML mixed logistic: far reaching ~ age + distance + (1 | infant)",
                           separation_by="age_group")
    rates = per_infant_far_rate(data, "age_group")
    comp = compare_groups(rates["9m"], rates["12m"])
    # Alignment: of the reaches each age group made, the share that could touch the ball.
    align = {}
    for g in ("9m", "12m"):
        sub = df[(df["age_group"] == g) & (df["reached"] == 1)]
        align[g] = float(sub["contact"].mean() * 100) if len(sub) else float("nan")
    t12, _ = gee("reached ~ trial_index", df[(df["age_group"] == "12m") & (df["far"] == 1)],
                 "GEE: 12-month far reaching over repeated presentations")
    curve = (df.groupby(["age_group", "distance_cm"])["reached"].mean() * 100).unstack(0)
    return {"gee": g_fit, "mixed": m_fit, "far_rate_by_age": comp, "per_infant": rates,
            "distance_form": distance_form(far, "C(age_group, Treatment('9m'))")
            if m_fit.table is not None else None,
            "alignment_percent_contact": align, "persistence_12m": t12, "curve": curve,
            "provenance": data.provenance}


def study2(data: InfantData) -> dict:
    df = _frame(data)
    far = df[df["far"] == 1].copy()
    from .inference import gee_contrast, gee_small_sample

    formula = "reached ~ C(walking_group, Treatment('non_walker'))"
    g = gee_small_sample(formula, far, separation_by="walking_group")
    g_fit = gee_table(far, formula, "GEE: far reaching ~ walking group", g)
    contrast = gee_contrast(g, {f"C(walking_group, Treatment('non_walker'))[T.{w}]": 0.5 for w in WALKERS})
    rates = per_infant_far_rate(data, "walking_group")
    walkers = np.concatenate([rates[w] for w in WALKERS if w in rates]) if any(w in rates for w in WALKERS) \
        else np.array([])
    comp = compare_groups(rates["non_walker"], walkers) if "non_walker" in rates and len(walkers) > 1 else None
    far["walker"] = far["walking_group"].isin(WALKERS).astype(int)
    ga = gee_small_sample("reached ~ walker * later", far, separation_by="walking_group")
    adj = gee_table(far, "reached ~ walker * later", "GEE: far reaching ~ walker x later trial", ga)
    adjust = None
    if ga.get("result") is not None and not ga["separated"]:
        adjust = {"non_walkers_later_vs_first": gee_contrast(ga, {"later": 1.0}),
                  "walkers_later_vs_first": gee_contrast(ga, {"later": 1.0, "walker:later": 1.0})}
    first = far[far["trial_index"] == 0]
    k, n = int(first["reached"].sum()), int(len(first))
    from statsmodels.stats.proportion import proportion_confint

    lo, hi = proportion_confint(k, n, method="wilson")
    by_group = (far.groupby("walking_group")["reached"].mean() * 100)
    by_group_trial = (far.groupby(["walking_group", "later"])["reached"].mean() * 100).unstack(1)
    nw = df[df["walking_group"] == "non_walker"]
    curve_nw = nw.groupby("distance_cm")["reached"].mean() * 100
    return {"gee": g_fit, "walkers_vs_non_walkers": contrast, "curve_non_walkers": curve_nw, "per_infant_comparison": comp,
            "per_infant": rates, "adjustment_fit": adj, "adjustment": adjust,
            "first_trial_far_percent": {"k": k, "n": n, "percent": 100 * k / n,
                                        "ci_low": 100 * lo, "ci_high": 100 * hi},
            "far_percent_by_group": by_group, "by_group_and_trial": by_group_trial,
            "provenance": data.provenance}

