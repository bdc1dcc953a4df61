"""Scenarios: the reference and files load into the system reconf-sim sees;
bad files raise reconf.InputError with the library's message, word for word
what reconf-sim prints."""
import numpy as np
import pytest

import reconf
from conftest import SCENARIOS, run_reconf_sim_stderr


def test_the_reference_has_two_engines_two_motors_and_nine_configurations():
    sc = reconf.Scenario()
    assert sc.units == ("E1", "E2", "M1", "M2")
    assert sc.groups == (("engine", "boost_leak", ("E1", "E2")),
                         ("motor", "eccentricity", ("M1", "M2")))
    assert len(sc.configurations) == 9
    assert sc.configurations[sc.standard] == "E1+E2/M1+M2"
    assert sc.configuration_index("E1+E2/M2") == 7
    assert sc.state_labels[2] == "M1 eccentricity"
    assert sc.param_labels == ("E1 c_p", "E1 c_n", "E2 c_p", "E2 c_n", "M1 alpha", "M2 alpha")
    assert sc.steps == 16 and sc.speed_mps.shape == (16,)


def test_wear_ranges_are_the_kinds_failure_levels_as_the_scenario_sets_them():
    # the engines' leak stops at max_leak_area_m2, the motors fail at
    # failure_eccentricity (docs/scenario.md)
    assert reconf.Scenario().wear_ranges == ((0.0, 0.01), (0.0, 0.01), (0.0, 10.0), (0.0, 10.0))
    sc = reconf.Scenario("[motor]\nfailure_eccentricity = 7.5\n[engine]\nmax_leak_area_m2 = 0.02\n")
    assert sc.wear_ranges == ((0.0, 0.02), (0.0, 0.02), (0.0, 7.5), (0.0, 7.5))


def test_the_mission_is_reconf_sims(sim_run):
    sc = reconf.Scenario()
    run = sim_run("--policy", "standard", "--monitor", "none", "--particles", 5)
    np.testing.assert_allclose(sc.speed_mps, run.column("speed_mps"), rtol=1e-5)
    np.testing.assert_allclose(sc.motor_power_kw, run.column("power_kw"), rtol=1e-5)
    assert np.all(sc.electrical_demand_kw > sc.motor_power_kw)


def test_a_file_loads_and_the_written_out_reference_is_the_reference():
    assert reconf.load(SCENARIOS / "reference.ini").fingerprint == reconf.Scenario().fingerprint
    three = reconf.load(SCENARIOS / "three_gensets.ini")
    assert len(three.configurations) == 21
    assert three.units[:3] == ("G1", "G2", "G3")
    assert three.fingerprint != reconf.Scenario().fingerprint
    restricted = reconf.load(SCENARIOS / "reference_restricted.ini")
    assert len(restricted.configurations) == 8
    m2 = restricted.units.index("M2")
    assert all(restricted.configurations[c].split("/")[1] == "M1" for c in restricted.allowed(4))
    assert m2 == 3


def test_dump_reads_back_to_the_same_system():
    sc = reconf.load(SCENARIOS / "three_motors.ini")
    again = reconf.Scenario(sc.dump())
    assert again.fingerprint == sc.fingerprint
    assert again.configurations == sc.configurations


@pytest.mark.parametrize("text", [
    "[engine]\nbogus = 1\n",
    "[system]\ngroups = gen\n",
    "[configurations]\nforbidden = E3/M1\n",
    "[mission]\nspeeds_mps = 4, x\n",
    "[maintenance]\nM2 = 17\n",
])
def test_a_bad_file_raises_the_message_reconf_sim_prints(tmp_path, text):
    path = tmp_path / "bad.ini"
    path.write_text(text)
    status, stderr = run_reconf_sim_stderr("--scenario", path)
    assert status == 2
    with pytest.raises(reconf.InputError) as info:
        reconf.load(path)
    assert "reconf-sim: " + str(info.value) == stderr
    assert info.value.status.startswith("RC_E_")
    assert isinstance(info.value, ValueError) and isinstance(info.value, RuntimeError)


def test_what_is_not_a_readable_text_file_is_refused(tmp_path):
    with pytest.raises(reconf.InputError, match="No such file"):
        reconf.load(tmp_path / "missing.ini")
    with pytest.raises(reconf.InputError, match="not a regular file"):
        reconf.load(tmp_path)
    big = tmp_path / "big.ini"
    big.write_bytes(b";" * (reconf.MAX_SCENARIO_BYTES + 1))
    with pytest.raises(reconf.InputError, match="too large"):
        reconf.load(big)
    with pytest.raises(reconf.InputError, match="NUL"):
        reconf.Scenario("[engine]\x00\n")


def test_configurations_and_steps_are_checked():
    sc = reconf.load(SCENARIOS / "reference_restricted.ini")
    with pytest.raises(reconf.InputError) as info:
        sc.configuration_index("E2/M1")  # forbidden there
    assert info.value.status == "RC_E_NOT_FOUND"
    with pytest.raises(reconf.InputError) as info:
        sc.configuration_index("E3/M1")
    assert info.value.status == "RC_E_PARSE"
    with pytest.raises(reconf.InputError, match="index 0..7"):
        sc.configuration_index(8)
    with pytest.raises(reconf.InputError, match="step 0..15"):
        sc.allowed(16)
    assert sc.fallback(4) == sc.configuration_index("E1+E2/M1")
