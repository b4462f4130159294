"""The multiverse typed (:func:`replication.study.multiverse.run`, ``multiverse.json``): per claim
the verdicts' shares over the readings, the share per choice and value, the logistic model, and
the readings themselves.  Map keys (claim ids, verdicts, config fields) stay keys; everything
else is an attribute, so a mistyped name raises :class:`~._read.NoSuchField`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from ._read import _block, _block_map, _blocks, _build, _Fields, _raw, _value


@dataclass(frozen=True)
class VerdictShare(_Fields):
    """One verdict's share of the readings (:func:`replication.study.multiverse.stats.shares`)."""

    share: float | None = _value()
    """the fraction of readings with this verdict"""
    count: int = _value()
    """how many readings"""
    ci95: tuple = _value()
    """the Wilson 95 % interval of the share (readings as units)"""
    mc_se: float | None = _value()
    """its Monte-Carlo standard error"""


@dataclass(frozen=True)
class Shares(_Fields):
    readings: int = _value()
    """the readings the shares are over"""
    by_verdict: Mapping = _block_map(VerdictShare)
    """verdict -> :class:`VerdictShare` (a verdict no reading gave is absent)"""


@dataclass(frozen=True)
class DecidingValue(_Fields):
    """The replicated share among the readings with one value of a deciding choice (``decided_by``)."""

    choice: str = _value()
    """the config field"""
    value: Any = _value()
    """its value"""
    readings: int = _value()
    """the readings with that value"""
    replicated_share: float | None = _value()
    """the fraction of them that replicate the claim"""


@dataclass(frozen=True)
class ValueShare(DecidingValue):
    """The replicated share among the readings with one value of one choice (``per_value``)."""

    ci95: tuple = _value()
    """its Wilson 95 % interval"""


@dataclass(frozen=True)
class ValueEffect(_Fields):
    value: Any = _value()
    """a value of the choice (against its first value)"""
    log_odds: float | None = _value()
    """the logistic model's coefficient (None where the value separates the outcome)"""
    odds_ratio_ci95: tuple | None = _value()
    """the odds ratio's Wald 95 % interval"""
    separated: bool = _value()
    """the value separates the outcome: no finite odds ratio"""


@dataclass(frozen=True)
class ChoiceEffect(_Fields):
    choice: str = _value()
    """the config field"""
    lr_chi2: float = _value()
    """the likelihood-ratio statistic of dropping the choice"""
    df: int = _value()
    """its degrees of freedom"""
    p: float = _value()
    """its p-value"""
    values: tuple = _blocks(ValueEffect)
    """each value's :class:`ValueEffect`"""


@dataclass(frozen=True)
class Logistic(_Fields):
    """The binomial GLM of replicated against every sampled choice (:func:`replication.study.multiverse.stats.logistic`)."""

    status: str = _value()
    """estimated, or why not"""
    choices: tuple = _blocks(ChoiceEffect)
    """one :class:`ChoiceEffect` per choice (empty when not estimable)"""
    deviance: float | None = _value(optional=True)
    """the full model's deviance (when estimated)"""


@dataclass(frozen=True)
class ClaimMultiverse(_Fields):
    """One claim over the multiverse."""

    shares: Shares = _block(Shares)
    """each verdict's share of the readings"""
    primary_verdict: str | None = _value()
    """the primary reading's verdict (the defaults measured like every reading)"""
    per_value: tuple = _blocks(ValueShare)
    """the replicated share per choice and value"""
    logistic: Logistic = _block(Logistic)
    """the logistic model"""
    decided_by: tuple = _blocks(DecidingValue)
    """the choices that decide the claim (Bonferroni), each value's share"""


@dataclass(frozen=True)
class Enrichment(_Fields):
    choice: str = _value()
    """the config field"""
    value: Any = _value()
    """its value"""
    share_all: float = _value()
    """its share among all readings"""
    share_paper_world: float = _value()
    """its share among the readings that replicate every claim"""
    enrichment: float | None = _value()
    """the ratio of the two"""


@dataclass(frozen=True)
class PaperWorld(_Fields):
    """The readings that replicate every claim at once."""

    readings: int = _value()
    """how many"""
    share: float | None = _value()
    """their fraction"""
    ci95: tuple = _value()
    """its Wilson 95 % interval"""
    at_least: Mapping = _raw()
    """k (as text) -> readings replicating at least k claims"""
    enrichment: tuple = _blocks(Enrichment)
    """the values over-represented among them (shown with enough of them)"""


@dataclass(frozen=True)
class Reading(_Fields):
    """One reading's verdicts and the key values they read: the primary reading (``defaults_reading``)."""

    verdicts: Mapping = _raw()
    """claim id -> verdict"""
    values: Mapping = _raw()
    """the key values the verdicts read (borders, reach rates)"""


@dataclass(frozen=True)
class SampledReading(Reading):
    """A sampled reading (``table``): its index and its value of every sampled choice."""

    reading: int = _value()
    """its index in the sample"""
    choices: Mapping = _raw()
    """config field -> sampled value"""


@dataclass(frozen=True)
class ErratumReading(Reading):
    """The primary reading with one value the paper rules out (``errata``)."""

    field: str = _value()
    """the not-equivalent value's field"""
    value: Any = _value()
    """that value"""
    reason: str = _value()
    """why the paper rules it out"""


@dataclass(frozen=True)
class HalfShare(_Fields):
    half: float = _value()
    """the share over the first half of the readings"""
    all: float = _value()
    """the share over all of them"""
    difference: float = _value()
    """half minus all"""
    mc_se: float = _value()
    """the Monte-Carlo standard error of the share over all"""
    within: bool = _value()
    """the difference is within ``z`` standard errors"""


@dataclass(frozen=True)
class Stability(_Fields):
    """The first half of the readings against all of them (:func:`replication.study.multiverse.stats.stability`)."""

    half_readings: int = _value()
    """the readings in the first half"""
    readings: int = _value()
    """all readings"""
    z: float = _value()
    """the Bonferroni z the differences are judged at"""
    shares: Mapping = _block_map(HalfShare)
    """"claim: verdict" -> :class:`HalfShare`"""
    all_within: bool = _value()
    """every difference is within ``z`` standard errors"""


@dataclass(frozen=True)
class Uniformity(_Fields):
    counts: tuple = _value()
    """how many readings took each retained value"""
    p: float = _value()
    """the chi-square p of uniform counts"""


@dataclass(frozen=True)
class Multiverse(_Fields):
    """The content of ``multiverse.json``."""

    schema: str = _value()
    """the record's schema name"""
    declaration: Mapping = _raw()
    """the declaration of the open choices, read before any run (:mod:`replication.core.declaration`)"""
    declaration_hash: str = _value()
    """its content hash"""
    sampled_fields: tuple = _value()
    """the choices with two or more retained values"""
    claims: Mapping = _block_map(ClaimMultiverse)
    """claim id -> :class:`ClaimMultiverse`"""
    paper_world: PaperWorld = _block(PaperWorld)
    """the readings that replicate every claim"""
    stability: Stability = _block(Stability)
    """the first half of the readings against all of them"""
    uniformity: Mapping = _block_map(Uniformity)
    """config field -> :class:`Uniformity` of its sampled values"""
    sampler_seed: int = _value()
    """the sampler's seed"""
    readings_requested: int = _value()
    """readings drawn"""
    dropped: list = _raw()
    """readings the drop rule removed, each with its reason"""
    seeds: tuple = _value()
    """the seeds of every reading"""
    seeds_per_reading: int = _value()
    """their number"""
    fast_training: bool = _value()
    """quick mode"""
    defaults_reading: Reading = _block(Reading)
    """the primary reading"""
    errata: tuple = _blocks(ErratumReading)
    """the primary reading with each not-equivalent value"""
    table: tuple = _blocks(SampledReading)
    """every sampled reading"""

    @property
    def n_readings(self) -> int:
        """the readings the claims' shares are over"""
        return next(iter(self.claims.values())).shares.readings


def as_multiverse(mv) -> Multiverse:
    """A :class:`Multiverse` from ``multiverse.json``'s dictionary (or the view itself)."""
    return mv if isinstance(mv, Multiverse) else _build(Multiverse, mv, "", False, None)
