"""Infant data: loaders that name file, row and problem; reconstruction; user data; statistics."""
import numpy as np
import pytest

from replication.infants import data, power, reconstruct, stats
from replication.core.io import sha256_file

HEADER = "infant_id,study,age_group,walking_group,distance_cm,trial_index,reached,contact,leaned"


def _write(tmp_path, rows, header=HEADER, name="bad.csv"):
    p = tmp_path / name
    p.write_text("\n".join([header, *rows]) + "\n")
    return p


@pytest.mark.parametrize("rows,header,needle", [
    (["a,1,9m,unknown,30,0,1,1,0"], HEADER.replace(",leaned", ""), "row 1 (the header): missing column(s) ['leaned']"),
    (["a,1,10m,unknown,30,0,1,1,0"], HEADER, "row 2, column 'age_group': constraint error in cell '10m': constraint \"enum\""),
    (["a,2,12m,crawler,30,0,1,1,0"], HEADER, "row 2, column 'walking_group': constraint error in cell 'crawler'"),
    (["a,1,9m,unknown,33,0,1,1,0"], HEADER, "distance 33 cm is not in Study 1's design"),
    (["a,1,9m,unknown,30,0,2,1,0"], HEADER, "row 2, column 'reached': constraint error in cell '2': constraint \"enum\" is \"[0, 1]\""),
    (["a,1,9m,unknown,30,0,1,1,0", "a,1,9m,unknown,30,0,0,0,0"], HEADER, "row 3, columns 'study'/'infant_id'/'distance_cm'/'trial_index' (the trial key): Row at position \"3\" violates the primary key: the same as in the row at position 2"),
    (["a,1,9m,unknown,30,-1,1,1,0"], HEADER, "row 2, column 'trial_index': constraint error in cell '-1': constraint \"minimum\" is \"0\""),
    (["a,1,9m,unknown,30,0,1,1"], HEADER, "row 2, column 'leaned': Row at position \"2\" has a missing cell"),
    # schema v2 / faults: every case names file, row and column
    (["a,1,9m,unknown,30,0,1,1,0", "a,1,12m,unknown,37,0,1,1,0"], HEADER, "row 3, columns 'age_group'/'walking_group': infant a"),
    ([",1,9m,unknown,30,0,1,1,0"], HEADER, "row 2, column 'infant_id': constraint error in cell '': constraint \"required\""),
    (["a,2,9m,non_walker,30,0,1,1,0"], HEADER, "row 2, column 'age_group': Study 2 infants are 12-month-olds"),
    (["a,1,9m,unknown,30,0,0,1,0"], HEADER, "row 2, column 'contact': contact = 1 with reached = 0"),
    (["a,1,9m,unknown,30,0,1,1,0,1,0"], HEADER + ",leaned,x", "duplicate column name(s) ['leaned']"),
    (["a;1;9m;unknown;30;0;1;1;0"], HEADER.replace(",", ";"), "separated by semicolons"),
    (["a,1,9m,unknown,30,0,1,1,0,1,"], HEADER + ",excluded,exclusion_reason", "an excluded row needs a reason"),
    (["a,1,9m,unknown,30cm,0,1,1,0"], HEADER, "row 2, column 'distance_cm': type error in cell '30cm'"),
    (["a,x,9m,unknown,30,0,1,1,0"], HEADER, "row 2, column 'study': type error in cell 'x'"),
    (["a,1,9m,unknown,30,0,1,1,0,7"], HEADER, "row 2: Row at position \"2\" has an extra value"),
    (["a,1,9m,unknown,30,0,1,1,0,x"], HEADER + ",age_days", "row 2, column 'age_days': type error in cell 'x'"),
    (["a,1,9m,unknown,30,0,1,1,0,3"], HEADER + ",communicated", "row 2, column 'communicated': constraint error"),
    (["a,1,9m,unknown,30,0,1,1,0", "a,1,9m,unknown,37,0,1,1,0", "a,1,9m,unknown,30,0,1,1,0"], HEADER,
     "row 4, columns 'study'/'infant_id'/'distance_cm'/'trial_index' (the trial key): Row at position \"4\" violates"),
])
def test_loader_errors_name_file_row_and_problem(tmp_path, rows, header, needle):
    p = _write(tmp_path, rows, header)
    with pytest.raises(data.InfantDataError) as e:
        data.load_trials(p)
    assert str(p) in str(e.value) and needle in str(e.value)


def test_reconstructed_files_are_labelled_and_match_their_checksums():
    sums = dict(line.split()[::-1] for line in (data.DATA_DIR / "SHA256SUMS").read_text().splitlines())
    for study in (1, 2):
        p = data.reconstructed_path(study)
        assert "reconstructed_not_authors_data" in p.name
        assert p.read_text().startswith(f"# {data.RECONSTRUCTED_LABEL}")
        assert sha256_file(p) == sums[p.name]
        d = data.load_study(study)
        assert d.is_reconstructed and d.provenance.startswith("Reconstructed")


def test_reconstruction_is_deterministic_and_reproduces_the_shipped_files(tmp_path):
    sums = reconstruct.write_reconstructed(directory=tmp_path)
    for name, h in sums.items():
        assert h == sha256_file(data.DATA_DIR / name)
    # the Data Package's hashes, header rows and generating parameters are those of the files
    assert (tmp_path / "datapackage.json").read_text() == (data.DATA_DIR / "datapackage.json").read_text()


@pytest.fixture(scope="module")
def study1_summary():
    """Study 1's summary of the shipped reconstruction (its two model fits take ~4 s), computed
    once for the tests that only read it."""
    return stats.study1(data.load_study(1))


def test_reconstruction_satisfies_the_claims_directions(study1_summary):
    s1 = study1_summary
    assert s1["far_rate_by_age"]["difference"] > 0
    assert s1["alignment_percent_contact"]["9m"] > s1["alignment_percent_contact"]["12m"]
    s2 = stats.study2(data.load_study(2))
    assert s2["per_infant_comparison"]["difference"] > 0
    assert s2["first_trial_far_percent"]["percent"] > 50
    assert s2["adjustment"]["non_walkers_later_vs_first"]["log_odds"] < 0


def test_user_supplied_data_replace_the_reconstruction_everywhere(tmp_path, monkeypatch):
    rng = np.random.default_rng(0)
    rows = []
    for g in ("non_walker", "walker_with_help", "independent_walker"):
        for i in range(5):
            for d in (30, 37, 47, 60, 70):
                for t in range(2):
                    r = int(rng.random() < (0.8 if g != "non_walker" or d < 42 else 0.2))
                    rows.append(f"{g}-{i},2,12m,{g},{d},{t},{r},{int(r and d < 42)},0")
    folder = tmp_path / "real"
    folder.mkdir()
    _write(folder, rows, name="study2.csv")
    monkeypatch.setenv(data.ENV_VAR, str(folder))
    d2 = data.load_study(2)
    assert d2.provenance.startswith("User-supplied data") and not d2.is_reconstructed
    s2 = stats.study2(d2)
    assert s2["provenance"].startswith("User-supplied")
    assert s2["per_infant_comparison"]["n_a"] == 5
    from replication.publish import figures

    fig = figures.fig1_far_reach_by_walking_group(s2)
    assert "User-supplied" in fig.axes[0].get_title()


def test_models_report_their_fit_status(study1_summary):
    """A model's ``converged`` is its fit's: True with a table on the reconstruction (whose fits
    converge), False with no table and a note when the ages separate the responses (every
    12-month-old far reach attempted, no 9-month-old one), where the log-odds diverge."""
    s1 = study1_summary
    for fit in (s1["gee"], s1["mixed"]):
        assert fit.converged is True and fit.table is not None
        assert set(fit.table.columns) == {"term", "estimate", "ci_low", "ci_high", "p"}
    far = stats._frame(data.load_study(1)).query("far == 1").copy()
    far["reached"] = (far["age_group"] == "12m").astype(int)
    rhs = "C(age_group, Treatment('9m')) + C(distance_cm)"
    separated = (stats.gee_table(far, "reached ~ " + rhs, "GEE", separation_by="age_group"),
                 stats.ml_mixed_logit(far, rhs, "mixed", separation_by="age_group"))
    for fit in separated:
        assert fit.converged is False and fit.table is None, fit.name
        assert any("separation" in n for n in fit.notes), fit.notes


def test_power_rises_with_effect_size_and_is_alpha_at_no_effect():
    p = power.simulate_power([1.0, 3.0, 20.0], [3], np.random.default_rng(2), n_sims=3000)
    pw = p["power"][0]
    assert pw[0] == pytest.approx(0.05, abs=0.02)  # seeded tolerance: 3000 sims, SE ~0.004
    assert pw[0] < pw[1] < pw[2] and pw[2] > 0.9


def test_power_rejects_impossible_inputs():
    with pytest.raises(ValueError, match="odds ratios"):
        power.simulate_power([0.0], [1], np.random.default_rng(0))
    with pytest.raises(ValueError, match="base_rate"):
        power.simulate_power([1.0], [1], np.random.default_rng(0), base_rate=1.5)


def test_bom_comments_exclusions_extra_columns_and_second_coder(tmp_path):
    rows = ["id#1,1,9m,unknown,30,0,1,1,0,0,,1,note", "b,1,9m,unknown,30,0,1,1,0,1,fussy,1,",
            "b,1,9m,unknown,37,0,0,0,0,0,,1,", "b,1,9m,unknown,37,0,1,0,0,0,,2,"]
    header = HEADER + ",excluded,exclusion_reason,coder_id,lab_note"
    p = tmp_path / "lab.csv"
    p.write_text("\ufeff# my lab's data\n" + "\n".join([header, *rows]) + "\n", encoding="utf-8")
    d = data.load_trials(p)
    assert d["infant_id"].tolist() == ["id#1", "b"]  # a '#' after the header is data (a leading one is
    # refused as a stray comment line: tests/test_hostile.py)
    assert any("1 excluded" in n for n in d.notes) and any("lab_note" in n for n in d.notes)
    assert d.reliability["n_double_coded"] == 1 and "kappa_reached" in d.reliability
    assert d["lab_note"].tolist() == ["note", ""]


def test_latin1_and_folders_get_clear_errors(tmp_path):
    p = tmp_path / "latin.csv"
    p.write_bytes((HEADER + "\nJos\xe9,1,9m,unknown,30,0,1,1,0\n").encode("latin-1"))
    with pytest.raises(data.InfantDataError, match="not UTF-8"):
        data.load_trials(p)
    with pytest.raises(data.InfantDataError, match="is a folder"):
        data.load_trials(tmp_path)


def test_the_same_infant_id_may_appear_in_both_studies(tmp_path):
    p = _write(tmp_path, ["a,1,12m,unknown,30,0,1,1,0", "a,2,12m,non_walker,30,0,1,1,0"])
    d = data.load_trials(p)
    assert len(d) == 2


def test_cohen_kappa():
    assert data.cohen_kappa([1, 0, 1, 0], [1, 0, 1, 0]) == 1.0
    assert data.cohen_kappa([1, 1, 0, 0], [1, 0, 1, 0]) == 0.0


def test_the_data_package_passes_frictionless_validation():
    from replication.infants import package

    assert package.validate() == []
    desc = data.package_descriptor()
    for res in desc["resources"]:
        if res["name"].startswith("study"):
            assert data.RECONSTRUCTED_LABEL in res["title"] and data.RECONSTRUCTED_LABEL in res["description"]
            assert res["schema"] == "trials.schema.json"
            assert res["x-generating-parameters"]["seed"] == reconstruct.ReconstructionParams().seed
    assert desc["licenses"] and desc["sources"]


def test_a_broken_data_package_is_reported_by_resource_row_and_field(tmp_path):
    import shutil

    from replication.infants import package

    for f in ("datapackage.json", "trials.schema.json", "claims.json", reconstruct.reconstructed_path(2).name):
        shutil.copy(data.DATA_DIR / f, tmp_path / f)
    p1 = reconstruct.reconstructed_path(1).name
    text = (data.DATA_DIR / p1).read_text().replace("\ns1-9m-01,1,9m,unknown,30,0,", "\ns1-9m-01,1,9m,unknown,3O,0,", 1)
    (tmp_path / p1).write_text(text)
    errors = package.validate(tmp_path / "datapackage.json")
    cells = [e for e in errors if e["type"] == "type-error"]
    assert cells and cells[0]["resource"] == "study1" and cells[0]["row"] == 6 and cells[0]["field"] == "distance_cm"
    assert any(e["type"] == "hash-count" or "hash" in e["type"] for e in errors)  # the checksum no longer matches


def test_the_loader_reads_its_column_rules_from_the_table_schema(tmp_path, monkeypatch):
    p = _write(tmp_path, ["a,1,15m,unknown,30,0,1,1,0"])
    with pytest.raises(data.InfantDataError, match="age_group"):
        data.load_trials(p)
    ts = data.table_schema()
    next(f for f in ts["fields"] if f["name"] == "age_group")["constraints"]["enum"].append("15m")
    monkeypatch.setattr(data, "table_schema", lambda: ts)
    assert data.load_trials(p)["age_group"].tolist() == ["15m"]


def test_the_shipped_files_carry_every_schema_column():
    names = [f["name"] for f in data.table_schema()["fields"]]
    for study in (1, 2):
        header = next(line for line in data.reconstructed_path(study).read_text().splitlines()
                      if not line.startswith("#"))
        assert header.split(",") == names
