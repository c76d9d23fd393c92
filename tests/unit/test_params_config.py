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
                                             r"'nav\.goal_tolerance'\?\)"):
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
    with pytest.raises(ParameterError, match=r"^robots = 0 is out of range: must be an integer >= 1$"):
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
    with pytest.raises(ParameterError, match="did you mean 'nav.goal_tolerance'"):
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
    assert (robot.radius, robot.v_max, robot.w_max) == (0.18, 0.3, 0.9)
    # the seed's acc_lim_x is the planner's sampling window; the body (Gazebo's kobuki) does not bind
    local = Scenario().local
    assert (local.acc_lim_x, local.sim_time, local.vx_samples, local.controller_frequency) == (
        0.05, 1.7, 20, 5.0)
    assert robot.acc_lin * Scenario().sim.dt > robot.v_max and nav.controller == "rollout"
    assert (nav.planner_patience, nav.controller_patience, nav.planner_frequency) == (1.0, 1.0, 0.0)
    assert (nav.oscillation_timeout, nav.oscillation_distance) == (30.0, 0.5)
    assert (lidar.beams, lidar.fov_deg, lidar.range_max) == (720, 180.0, 60.0)
    assert math.isclose(nav.inflation_radius, 0.55) and nav.goal_tolerance == 0.5
    assert Scenario().mapping.used_range == 50.0 and Scenario().sim.dt == 0.1


# -- ranges ---------------------------------------------------------------------------------------

# Fields without a declared range, and why: a name checked against its registry when the run is
# built (the sensor protocol is an extension point), and a polygon (not a scalar).
UNRANGED = {"sim.sensor": "checked by mrexplore.sim.sensors.make_sensor",
            "local.footprint": "a polygon, not a number",
            "failures.schedule": "a list 'robot@time;...', checked by FailuresConfig.scheduled"}


@dataclasses.dataclass(frozen=True)
class Bounded:
    beams: int = param(720, "number of beams", ge=1)
    rate: float = param(1.0, "a rate [Hz]", gt=0.0)
    share: float = param(0.5, "a share", gt=0.0, le=1.0)
    mode: str = param("own", "a mode", choices=("own", "merged"))
    free: float = param(2.0, "no range")


def test_range_text_and_membership():
    from mrexplore.params import Range

    assert Range(gt=0.0, le=1.0).text() == "in (0, 1]"
    assert Range(ge=0, lt=8).text() == "in [0, 8)"
    assert Range(ge=1).text() == ">= 1" and Range(le=0.0).text() == "<= 0"
    assert Range(choices=(100, -1)).text() == "one of 100, -1"
    share = Range(gt=0.0, le=1.0)
    assert share.contains(1.0) and share.contains(1e-9)
    assert not share.contains(0.0) and not share.contains(1.0 + 1e-12)
    assert not Range(gt=0.0).contains(math.inf) and not Range(ge=0.0).contains(math.nan)
    assert Range(choices=(1, 0)).contains(1) and not Range(choices=(1, 0)).contains(True)
    with pytest.raises(ValueError, match="one lower bound"):
        Range(gt=0.0, ge=0.0)
    with pytest.raises(ValueError, match="bounds or choices"):
        Range(ge=0.0, choices=(1,))


@pytest.mark.parametrize(("key", "value", "message"), [
    ("beams", "-5", "bounded.beams = -5 is out of range: must be an integer >= 1"),
    ("beams", 0, "bounded.beams = 0 is out of range: must be an integer >= 1"),
    ("rate", "0", "bounded.rate = 0.0 is out of range: must be a number > 0"),
    ("rate", "inf", "bounded.rate = inf is out of range: must be a number > 0"),
    ("share", 1.5, "bounded.share = 1.5 is out of range: must be a number in (0, 1]"),
    ("share", "-0.1", "bounded.share = -0.1 is out of range: must be a number in (0, 1]"),
    ("mode", "both", "bounded.mode = 'both' is out of range: must be one of 'own', 'merged'"),
])
def test_replace_checked_refuses_values_out_of_range_in_one_line(key, value, message):
    with pytest.raises(ParameterError) as caught:
        replace_checked(Bounded(), {key: value}, "bounded")
    assert str(caught.value) == message


def test_replace_checked_accepts_the_bounds_themselves_and_unbounded_fields():
    edge = replace_checked(Bounded(), {"beams": 1, "share": 1, "free": -1e9, "mode": "merged"})
    assert (edge.beams, edge.share, edge.free, edge.mode) == (1, 1.0, -1e9, "merged")


def test_the_range_is_checked_before_the_dataclass_own_check():
    # RRTParams.__post_init__ has its own message; the declared range must speak first
    from mrexplore.strategies.rrt.strategy import RRTParams

    with pytest.raises(ParameterError, match=r"^rrt\.rate = 0\.0 is out of range: must be a "
                                             r"number > 0$"):
        replace_checked(RRTParams(), {"rate": "0"}, "rrt")


def _param_classes():
    from mrexplore.strategies import all_specs

    classes = [(name, cls) for name, cls in SECTIONS.items()]
    seen = set()
    for name, spec in sorted(all_specs().items()):
        if spec.params_cls not in seen:
            seen.add(spec.params_cls)
            classes.append((name, spec.params_cls))
    return classes


@pytest.mark.parametrize(("where", "cls"), _param_classes(), ids=[n for n, _ in _param_classes()])
def test_every_parameter_has_a_range(where, cls):
    from typing import get_type_hints

    from mrexplore.params import field_range

    hints = get_type_hints(cls)
    missing = [f"{where}.{f.name}" for f in dataclasses.fields(cls)
               if hints[f.name] is not bool and field_range(cls, f.name) is None
               and f"{where}.{f.name}" not in UNRANGED]
    assert not missing, f"give these a range in their param(...): {missing}"


def test_every_default_and_preset_lies_in_its_range():
    from mrexplore.params import check_ranges
    from mrexplore.strategies import all_specs, strategy_params

    Scenario().check()  # top-level keys, every section, the rules between keys
    for name in all_specs():
        check_ranges(strategy_params(name), name)  # the defaults with the preset applied


def test_top_level_ranges_seed_and_robots():
    with pytest.raises(ParameterError, match=r"^seed = -1 is out of range: must be an integer >= 0$"):
        apply_settings(Scenario(), {"seed": "-1"})
    assert apply_settings(Scenario(), {"seed": 0}).seed == 0
    with pytest.raises(ParameterError, match=r"^robots = -2 is out of range"):
        apply_settings(Scenario(), {"robots": -2})


@pytest.mark.parametrize(("settings", "message"), [
    ({"lidar.range_min": 5.0, "lidar.range_max": 4.0},
     "lidar.range_min = 5.0 and lidar.range_max = 4.0: need lidar.range_min < lidar.range_max"),
    ({"lidar.range_min": 3.0, "mapping.used_range": 2.0},
     "mapping.used_range = 2.0 and lidar.range_min = 3.0: need mapping.used_range > lidar.range_min"),
    ({"robot.v_min": 0.5}, "robot.v_min = 0.5 and robot.v_max = 0.3: need robot.v_min <= robot.v_max"),
    ({"robot.w_min_in_place": 2.0}, "robot.w_min_in_place = 2.0 and robot.w_max = 0.9"),
    ({"lidar.offset_x": -0.3}, "lidar.offset_x = -0.3 and robot.radius = 0.18: need |lidar.offset_x|"),
    ({"local.min_vel_x": 0.4}, "local.min_vel_x = 0.4 and local.max_vel_x = 0.3"),
])
def test_scenario_check_refuses_keys_that_contradict_each_other(settings, message):
    scenario = apply_settings(Scenario(), settings)  # each value alone is in its range
    with pytest.raises(ParameterError) as caught:
        scenario.check()
    assert str(caught.value).startswith(message) and "\n" not in str(caught.value)


def test_scenario_check_also_catches_scenarios_built_in_python():
    bad = dataclasses.replace(Scenario(), seed=-3)
    with pytest.raises(ParameterError, match=r"^seed = -3 is out of range"):
        bad.check()
    with pytest.raises(ParameterError, match=r"^lidar\.beams = 0 is out of range"):
        dataclasses.replace(Scenario(), lidar=LidarConfig(beams=0)).check()


def test_split_unit_takes_the_first_bracket():
    from mrexplore.params import split_unit

    assert split_unit("max forward speed [m/s] (max_vel_x)") == ("m/s", "max forward speed (max_vel_x)")
    assert split_unit("[cells] walk: steps") == ("cells", "walk: steps")
    assert split_unit("number of beams") == ("", "number of beams")
    assert split_unit("a radius [m], then more") == ("m", "a radius, then more")


# -- "did you mean" over every section --------------------------------------------------------------


@pytest.mark.parametrize(("settings", "suggestion"), [
    ({"lidar.goal_tolerance": 1}, "nav.goal_tolerance"),     # right name, wrong section
    ({"nav.goal_tolernce": 1}, "nav.goal_tolerance"),        # a typo in the right section
    ({"sim.beams": 90}, "lidar.beams"),
    ({"robot.stop_at": 0.9}, "sim.stop_at"),
])
def test_unknown_section_keys_suggest_the_full_key_from_any_section(settings, suggestion):
    with pytest.raises(ParameterError, match=rf"\(did you mean '{suggestion}'\?\)$"):
        apply_settings(Scenario(strategy="nearest"), settings)


def test_bare_keys_of_no_strategy_suggest_a_section_key():
    from mrexplore.experiments.settings import check_scenario

    scenario = apply_settings(Scenario(strategy="nearest"), {"goal_tolerance": "0.3"})
    with pytest.raises(ParameterError, match=r"^unknown parameter 'nearest\.goal_tolerance' "
                                             r"\(did you mean 'nav\.goal_tolerance'\?\)$"):
        check_scenario(scenario)
    typo = apply_settings(Scenario(strategy="cfe"), {"c_wieght": "2"})
    with pytest.raises(ParameterError, match=r"did you mean 'cfe\.c_weight'"):
        check_scenario(typo)
    ok = apply_settings(Scenario(strategy="cfe"), {"c_weight": "2"})
    assert check_scenario(ok) is ok


def test_suggest_key_prefers_the_section_given_and_is_empty_when_nothing_is_close():
    from mrexplore.experiments.settings import suggest_key

    assert suggest_key("inflation_radius", prefer="local") == " (did you mean 'local.inflation_radius'?)"
    assert suggest_key("inflation_radius", prefer="nav") == " (did you mean 'nav.inflation_radius'?)"
    assert suggest_key("zzzzqqq") == ""
    assert suggest_key("c_weight", strategy="cfe") == " (did you mean 'cfe.c_weight'?)"


def test_a_key_of_another_strategy_is_refused():
    with pytest.raises(ParameterError, match=r"^'rrt\.rate' is a parameter of strategy 'rrt', but "
                                             r"the run uses strategy 'nearest'$"):
        apply_settings(Scenario(strategy="nearest"), {"rrt.rate": 5})
    # cfe-thesis is cfe with a preset: cfe's keys reach it
    thesis = apply_settings(Scenario(strategy="cfe-thesis"), {"cfe.c_weight": 2})
    assert thesis.strategy_overrides() == {"c_weight": 2}
    # the strategy named in the same settings counts
    assert apply_settings(Scenario(), {"strategy": "rrt", "rrt.rate": 5}).strategy == "rrt"


# -- start poses set the team size ------------------------------------------------------------------


def test_explicit_start_poses_set_the_team_size_unless_robots_is_given():
    assert apply_settings(Scenario(), {"start": "0,0,0;1,0,0"}).robots == 2
    assert apply_settings(Scenario(), {"start": "0,0;1,0;2,0;3,0"}).robots == 4
    assert apply_settings(Scenario(), {"start": "0,0,0;1,0,0", "robots": 3}).robots == 3
    assert apply_settings(Scenario(robots=5), {"start": "far"}).robots == 5
    assert apply_settings(Scenario(robots=5), {"seed": 2}).robots == 5
    assert scenario_from_dict({"start": "0,0,0;-1,0,0;1,0,0;2,0,0"}).robots == 4
    with pytest.raises(InputError, match="start poses: item 2"):
        apply_settings(Scenario(), {"start": "0,0,0;x,0,0"})


# -- plugins in scenario files ----------------------------------------------------------------------

PLUGIN = '''
import dataclasses
from mrexplore.params import param
from mrexplore.strategies import StrategySpec, make_strategy, register


@dataclasses.dataclass(frozen=True)
class P:
    rate_hz: float = param(1.0, "decisions per simulated second [Hz]", gt=0.0)
    reach: int = param(NUMBER, "a parameter only this strategy has", ge=0)


register(StrategySpec("NAME", "nearest under another name", P,
                      lambda params: make_strategy("nearest")))
'''


def write_plugin(folder, name: str, number: int = 1):
    path = folder / f"{name.replace('-', '_')}.py"
    path.write_text(PLUGIN.replace("NAME", name).replace("NUMBER", str(number)))
    return path


def test_scenario_file_plugins_are_relative_to_the_file(tmp_path, monkeypatch):
    from mrexplore import strategies
    from mrexplore.experiments.settings import check_scenario

    monkeypatch.setattr(strategies, "REGISTRY", dict(strategies.REGISTRY))
    (tmp_path / "lib").mkdir()
    write_plugin(tmp_path / "lib", "plug-scenario", 7)
    config = tmp_path / "run.yaml"
    config.write_text("plugins: [lib/plug_scenario.py]\nstrategy: plug-scenario\n"
                      "strategy_params: {reach: 3}\n")
    monkeypatch.chdir(tmp_path / "lib")  # not the folder the path is relative to
    scenario = check_scenario(load_scenario(config))
    assert scenario.strategy == "plug-scenario" and scenario.strategy_overrides() == {"reach": 3}
    bad = tmp_path / "bad.yaml"
    bad.write_text("plugins: [nowhere.py]\n")
    with pytest.raises(ParameterError, match="strategy plugin not found"):
        load_scenario(bad)
    worse = tmp_path / "worse.yaml"
    worse.write_text("plugins: 3\n")
    with pytest.raises(ParameterError, match="'plugins' must be a list of Python files"):
        load_scenario(worse)


def test_a_plugin_loads_once_from_its_file_or_from_its_text(tmp_path, monkeypatch):
    from mrexplore import strategies

    monkeypatch.setattr(strategies, "REGISTRY", dict(strategies.REGISTRY))
    path = write_plugin(tmp_path, "plug-text", 4)
    assert strategies.load_plugin(path) == ("plug-text",)
    assert strategies.load_plugin(str(path)) == ("plug-text",)  # cached: not imported again
    name, text = strategies.plugin_source(path)
    assert name == "plug_text.py" and text == path.read_text()
    # a worker without the file: the same text is recognised and not imported twice
    assert strategies.load_plugin_source(name, text) == ("plug-text",)
    # another text is written to a private temporary file and imported from there
    other = PLUGIN.replace("NAME", "plug-text-2").replace("NUMBER", "5")
    monkeypatch.setattr(strategies.tempfile, "gettempdir", lambda: str(tmp_path / "tmp"))
    assert strategies.load_plugin_source("two.py", other) == ("plug-text-2",)
    assert strategies.strategy_params("plug-text-2").reach == 5
    copies = list((tmp_path / "tmp").rglob("two.py"))
    assert len(copies) == 1 and copies[0].read_text() == other
    assert strategies.load_plugin_source("two.py", other) == ("plug-text-2",)
