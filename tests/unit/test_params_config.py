"""params and config: checked overrides with "did you mean", --set parsing, scenario files."""

from __future__ import annotations

import dataclasses
import math

import pytest

from mrexplore.config import (
    SECTIONS,
    LidarConfig,
    NavConfig,
    RobotConfig,
    Scenario,
)
from mrexplore.errors import InputError
from mrexplore.experiments.settings import (
    apply_settings,
    load_scenario,
    parse_set_options,
    scenario_from_dict,
)
from mrexplore.params import ParameterError, describe, did_you_mean, param, replace_checked


@dataclasses.dataclass(frozen=True)
class Knobs:
    flag: bool = param(False, "a switch")
    count: int = param(3, "a count")
    gain: float = param(1.5, "a gain [1/s]")
    label: str = param("x", "a name")


# -- params ---------------------------------------------------------------------------------------


def test_parameter_error_is_an_input_error():
    assert issubclass(ParameterError, InputError)


def test_replace_checked_converts_strings_to_the_field_types():
    knobs = replace_checked(Knobs(), {"flag": "yes", "count": "7", "gain": " 2.5 ", "label": 12})
    assert knobs == Knobs(flag=True, count=7, gain=2.5, label="12")
    assert replace_checked(Knobs(), {"flag": "Off"}).flag is False
    assert replace_checked(Knobs(), {"flag": True}).flag is True
    assert replace_checked(Knobs(), {"count": 4.0}).count == 4
    assert replace_checked(Knobs(), {"count": "40.0"}).count == 40
    assert replace_checked(Knobs(), {"gain": 3}).gain == 3.0


def test_replace_checked_without_overrides_returns_the_same_object():
    knobs = Knobs()
    assert replace_checked(knobs, {}) is knobs


@pytest.mark.parametrize(("key", "value"), [
    ("flag", "maybe"), ("flag", 2), ("count", "three"), ("count", 2.5), ("count", True),
    ("gain", "fast"), ("gain", "nan"), ("gain", True), ("gain", None),
])
def test_replace_checked_refuses_values_of_the_wrong_type_naming_the_key(key, value):
    with pytest.raises(ParameterError, match=rf"^knobs\.{key}: .* is not a valid"):
        replace_checked(Knobs(), {key: value}, "knobs")


def test_replace_checked_refuses_a_non_integer_string_for_an_int():
    # "2.5" for an int must be refused like the float 2.5 is, not truncated to 2
    with pytest.raises(ParameterError, match="count"):
        replace_checked(Knobs(), {"count": "2.5"}, "knobs")
    with pytest.raises(ParameterError, match="beams"):
        replace_checked(LidarConfig(), {"beams": "360.5"}, "lidar")


def test_replace_checked_refuses_unknown_keys_with_a_suggestion():
    with pytest.raises(ParameterError, match=r"unknown parameter 'knobs\.gian' \(did you mean "
                                             r"'gain'\?\)"):
        replace_checked(Knobs(), {"gian": 1.0}, "knobs")
    with pytest.raises(ParameterError, match=r"^unknown parameter 'zzz'$"):
        replace_checked(Knobs(), {"zzz": 1.0})


def test_did_you_mean():
    assert did_you_mean("radious", ["radius", "v_max"]) == " (did you mean 'radius'?)"
    assert did_you_mean("qqq", ["radius", "v_max"]) == ""
    assert did_you_mean("x", []) == ""


def test_describe_lists_fields_defaults_and_help_in_order():
    assert describe(Knobs) == [("flag", False, "a switch"), ("count", 3, "a count"),
                               ("gain", 1.5, "a gain [1/s]"), ("label", "x", "a name")]
    assert describe(Knobs(count=9))[1] == ("count", 9, "a count")


@pytest.mark.parametrize("section", list(SECTIONS.values()), ids=list(SECTIONS))
def test_every_config_field_has_a_help_text(section):
    for name, default, help_text in describe(section):
        assert help_text, name
        assert default is not dataclasses.MISSING


# -- config ---------------------------------------------------------------------------------------


def test_apply_settings_changes_sections_and_top_level_keys():
    scenario = apply_settings(Scenario(), {
        "nav.goal_tolerance": "0.3", "robot.radius": 0.2, "lidar.beams": "360",
        "robots": "2", "seed": 7, "world": "maze", " start ": "far",
    })
    assert scenario.nav == dataclasses.replace(NavConfig(), goal_tolerance=0.3)
    assert scenario.robot == dataclasses.replace(RobotConfig(), radius=0.2)
    assert scenario.lidar.beams == 360
    assert (scenario.robots, scenario.seed, scenario.world, scenario.start) == (2, 7, "maze", "far")
    assert Scenario().nav.goal_tolerance == 0.5  # the defaults are untouched


def test_apply_settings_sends_bare_and_strategy_keys_to_strategy_params():
    scenario = apply_settings(Scenario(), {"c_weight": "3", "cfe.d_weight": 2,
                                           "strategy.alpha": "x"})
    assert scenario.strategy_params == (("alpha", "x"), ("c_weight", "3"), ("d_weight", 2))
    assert scenario.strategy_overrides() == {"alpha": "x", "c_weight": "3", "d_weight": 2}
    # later settings add to and override earlier ones
    again = apply_settings(scenario, {"c_weight": 5})
    assert again.strategy_overrides() == {"alpha": "x", "c_weight": 5, "d_weight": 2}


def test_apply_settings_refuses_an_unknown_key_with_a_suggestion():
    with pytest.raises(ParameterError, match=r"'nav\.goal_tolernce' \(did you mean "
                                             r"'goal_tolerance'\?\)"):
        apply_settings(Scenario(), {"nav.goal_tolernce": "0.3"})


def test_apply_settings_refuses_an_unknown_section_with_a_suggestion():
    with pytest.raises(ParameterError, match=r"unknown section 'navv' .*did you mean 'nav'"):
        apply_settings(Scenario(), {"navv.goal_tolerance": "0.3"})
    with pytest.raises(ParameterError, match=r"did you mean 'nearest'"):
        apply_settings(Scenario(), {"neerest.k": 1})


def test_apply_settings_refuses_non_numeric_values_naming_the_key():
    with pytest.raises(ParameterError, match=r"nav\.goal_tolerance: 'abc' is not a valid float"):
        apply_settings(Scenario(), {"nav.goal_tolerance": "abc"})
    with pytest.raises(ParameterError, match=r"^robots: "):
        apply_settings(Scenario(), {"robots": "three"})
    with pytest.raises(ParameterError, match=r"^seed: "):
        apply_settings(Scenario(), {"seed": "1.5"})
    with pytest.raises(ParameterError, match="at least 1 robot"):
        apply_settings(Scenario(), {"robots": "0"})


def test_apply_settings_refuses_a_non_integer_team_size():
    # a scenario file's "robots: 2.5" must be refused like "robots: three", not truncated to 2
    with pytest.raises(ParameterError, match="robots"):
        apply_settings(Scenario(), {"robots": 2.5})


@pytest.mark.parametrize("seed", [2**53 + 1, 12345678901234567891, 2**127 - 1])
def test_large_seeds_are_kept_exactly(seed):
    # a seed is an identity (same seed = same run): no rounding through float, whether it comes
    # as a YAML integer or as --set text
    assert apply_settings(Scenario(), {"seed": seed}).seed == seed
    assert apply_settings(Scenario(), {"seed": str(seed)}).seed == seed
    assert scenario_from_dict({"seed": seed}).seed == seed


def test_large_int_parameters_are_kept_exactly():
    assert replace_checked(Knobs(), {"count": str(2**53 + 1)}).count == 2**53 + 1
    assert replace_checked(Knobs(), {"count": 2**53 + 1}).count == 2**53 + 1


def test_parse_set_options():
    assert parse_set_options(["nav.goal_tolerance=0.3", " c_weight = 3 ", "world=a=b"]) == {
        "nav.goal_tolerance": "0.3", "c_weight": "3", "world": "a=b"}
    assert parse_set_options([]) == {}
    for bad in ("nav.goal_tolerance", "=3", " =3"):
        with pytest.raises(ParameterError, match="key=value"):
            parse_set_options([bad])


def test_scenario_from_dict_reads_nested_sections_and_strategy_params():
    scenario = scenario_from_dict({
        "world": "blocks", "robots": 2, "strategy": "nearest",
        "nav": {"goal_tolerance": 0.4}, "sim": {"max_time": 600},
        "strategy_params": {"k": 2},
    })
    assert scenario.world == "blocks" and scenario.robots == 2 and scenario.strategy == "nearest"
    assert scenario.nav.goal_tolerance == 0.4 and scenario.sim.max_time == 600.0
    assert isinstance(scenario.sim.max_time, float)
    assert scenario.strategy_params == (("k", 2),)
    with pytest.raises(ParameterError, match="mapping"):
        scenario_from_dict(["world", "blocks"])  # type: ignore[arg-type]
    with pytest.raises(ParameterError, match=r"did you mean 'nav'"):
        scenario_from_dict({"nva": {"goal_tolerance": 0.4}})


def test_to_dict_and_scenario_from_dict_round_trip():
    scenario = apply_settings(Scenario(), {"world": "maze", "robots": 4, "seed": 9,
                                           "nav.lookahead": 0.8, "lidar.beams": 90,
                                           "mapping.hit_extension": 0.0, "c_weight": 2.0})
    assert scenario_from_dict(scenario.to_dict()) == scenario


def test_load_scenario(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text("world: office\nrobots: 2\nnav:\n  goal_tolerance: 0.25\n")
    scenario = load_scenario(path)
    assert scenario.robots == 2 and scenario.nav.goal_tolerance == 0.25
    base = Scenario(seed=5)
    assert load_scenario(path, base).seed == 5
    empty = tmp_path / "empty.yaml"
    empty.write_text("")
    assert load_scenario(empty) == Scenario()
    with pytest.raises(ParameterError, match="not found"):
        load_scenario(tmp_path / "missing.yaml")
    broken = tmp_path / "broken.yaml"
    broken.write_text("nav: [unclosed\n")
    with pytest.raises(ParameterError, match="not valid YAML"):
        load_scenario(broken)
    typo = tmp_path / "typo.yaml"
    typo.write_text("nav:\n  goal_tolerence: 0.25\n")
    with pytest.raises(ParameterError, match="did you mean 'goal_tolerance'"):
        load_scenario(typo)


def test_scenario_name_follows_the_seed_pattern():
    assert Scenario(world="office", start="near", strategy="nearest", seed=3).name() == \
        "office_near_nearest_3"
    assert Scenario(world="maps/lab.yaml", start="far", strategy="cfe", seed=1).name() == \
        "lab_far_cfe_1"
    assert Scenario(world="maze", start="0,0,0;1,0,0", strategy="rrt", seed=2).name() == \
        "maze_custom_rrt_2"
    assert Scenario(run_name="mine").name() == "mine"


def test_config_defaults_are_the_seed_set_up():
    # DESIGN.md "Fidelity defaults"
    robot, lidar, nav = RobotConfig(), LidarConfig(), NavConfig()
    assert (robot.radius, robot.v_max, robot.w_max, robot.acc_lin) == (0.18, 0.3, 0.9, 0.05)
    assert (lidar.beams, lidar.fov_deg, lidar.range_max) == (720, 180.0, 60.0)
    assert math.isclose(nav.inflation_radius, 0.55) and nav.goal_tolerance == 0.5
    assert Scenario().mapping.used_range == 50.0 and Scenario().sim.dt == 0.1
