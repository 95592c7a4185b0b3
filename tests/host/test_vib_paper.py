"""The paper's Table 2 and the C7 verdict (haac.vib.paper)."""

import math
import re
from pathlib import Path

import pytest

from haac.errors import UsageError
from haac.vib.paper import PAPER_TABLE2, assign_roles, c7_verdict, compare, role_of_label


def test_paper_numbers_as_docs_vibration_md_quotes_them():
    """PAPER_TABLE2 against the paper's Table 2 as docs/vibration.md quotes it (the repository's
    transcription of the paper): a typo in either fails."""
    text = " ".join((Path(__file__).resolve().parents[2] / "docs" / "vibration.md").read_text().split())
    quote = re.search(r"The paper's Table 2 \(PD-AC (.*?); HAAC (.*?)\) is shown", text)
    assert quote, "docs/vibration.md no longer quotes Table 2"
    for role, part in zip(("pdac", "haac"), quote.groups(), strict=True):
        numbers = [float(x) for x in re.findall(r"\d+(?:\.\d+)?(?:e-?\d+)?", part)]
        p = PAPER_TABLE2[role]
        assert numbers == [p["speed_min_rpm"], p["speed_max_rpm"], p["mean_accel_g"], p["mean_disp_mm"],
                           p["var_accel_g2"], p["var_disp_mm2"]], role


def test_paper_variances_plausible_in_g2_and_mm2():
    """Read as g^2 and mm^2 the spreads are a fraction of the means (coefficient of variation 0.2-0.4),
    as for RMS values of one curve across speeds."""
    for p in PAPER_TABLE2.values():
        cv_a = math.sqrt(p["var_accel_g2"]) / p["mean_accel_g"]
        cv_d = math.sqrt(p["var_disp_mm2"]) / p["mean_disp_mm"]
        assert 0.1 < cv_a < 0.5 and 0.1 < cv_d < 0.5


def test_c7_on_the_papers_own_numbers():
    v = c7_verdict(PAPER_TABLE2["pdac"], PAPER_TABLE2["haac"])
    assert v["status"] == "reproduced"
    assert v["var_accel_g2"]["haac_smaller"] and v["var_disp_mm2"]["haac_smaller"]


@pytest.mark.parametrize("ha_acc,ha_disp,status", [
    (1e-6, 1e-5, "reproduced"), (3e-5, 1e-5, "not reproduced"), (1e-6, 3e-4, "not reproduced"),
    (None, 1e-5, "undecided")])
def test_c7_needs_both_variances_smaller(ha_acc, ha_disp, status):
    pd = {"var_accel_g2": 2e-5, "var_disp_mm2": 2e-4}
    assert c7_verdict(pd, {"var_accel_g2": ha_acc, "var_disp_mm2": ha_disp})["status"] == status
    assert c7_verdict(None, pd)["status"] == "undecided"


def test_roles_from_names_controllers_and_options():
    assert role_of_label("PD-AC run") == "pdac" and role_of_label("my_haac") == "haac" and role_of_label("x") is None
    assert assign_roles(["pdac_1", "haac_1"], {}) == {"pdac": "pdac_1", "haac": "haac_1"}
    # the recording's controller beats the name
    assert assign_roles(["a", "b"], {"a": "HAAC", "b": "PDAC"}) == {"pdac": "b", "haac": "a"}
    assert assign_roles(["pdac", "haac"], {}, pdac="haac", haac="pdac") == {"pdac": "haac", "haac": "pdac"}
    assert assign_roles(["x", "y"], {}) == {"pdac": None, "haac": None}
    with pytest.raises(UsageError, match="several labels look like PD-AC"):
        assign_roles(["pdac1", "pdac2"], {})
    with pytest.raises(UsageError, match="no such label"):
        assign_roles(["a"], {}, pdac="b")


def test_compare_block():
    s_pd = {"speed_min_rpm": 300.0, "speed_max_rpm": 1600.0, "n_speeds": 14, "mean_accel_g": 0.015,
            "var_accel_g2": 2e-5, "mean_disp_mm": 0.04, "var_disp_mm2": 2e-4}
    s_ha = dict(s_pd, speed_min_rpm=700.0, var_accel_g2=1e-5, var_disp_mm2=1e-4)
    c = compare({"p": s_pd, "h": s_ha}, {"pdac": "p", "haac": "h"})
    assert c["c7"]["computed"]["status"] == "reproduced"
    assert c["rows"][0]["speed_range_matches_paper"] is True
    assert c["rows"][1]["speed_range_matches_paper"] is False  # 700 rpm, not the paper's 600
    assert c["rows"][0]["ratio_computed_to_paper"]["var_accel_g2"] == pytest.approx(2e-5 / 2.0019e-5)
    assert "g^2 and mm^2" in c["reading"]
