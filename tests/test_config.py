"""One configuration: every default in GraspConfig, read by the CLI, Procedure 1 and the
diagram; the named controller configurations do what their names say."""

from __future__ import annotations

from dataclasses import fields, replace

import numpy as np
import pytest

from drake_holegrasp.cli import build_parser
from drake_holegrasp.config import GraspConfig, override
from drake_holegrasp.grasping.task_map import (
    CONTROLLERS,
    ControllerParams,
    controller_params,
    jacobian_transpose_step,
)
from drake_holegrasp.procedure1 import Procedure1Config


def test_cli_defaults_are_the_config_defaults():
    config = GraspConfig()
    for command in ("grasp", "hypotheses"):
        args = build_parser().parse_args([command, "cup", *(["--out", "x"] * (command != "grasp"))])
        assert args.clearance == config.planning.clearance
        assert args.max_time == config.simulation.max_time
        assert controller_params(args.controller) == config.controller


def test_procedure1_config_is_a_grasp_config_and_the_procedures_own_groups():
    cfg = override(Procedure1Config(), clearance=0.02, max_hypotheses=3, cage=True)
    grasp = cfg.grasp
    assert type(grasp) is GraspConfig and grasp.planning.clearance == 0.02
    assert cfg.run.max_hypotheses == 3 and cfg.test.cage is True
    assert [f.name for f in fields(Procedure1Config)] == ["grasp", "finish", "test", "run", "grip",
                                                         "search"]
    assert [f.name for f in fields(GraspConfig)] == ["loops", "planning", "plant", "simulation",
                                                     "scene", "controller", "auto_grasp",
                                                     "sampling"]
    doc = cfg.to_json()
    assert tuple(doc["grasp"]["controller"]["weights"]) == ControllerParams().weights
    assert doc["test"]["cage"] is True and doc["grasp"]["planning"]["clearance"] == 0.02


def test_every_setting_has_one_name_alone_and_one_path():
    """Each setting of a group may be named alone (the flat form of configs from before the
    groups); the names are unique, and each leads to the field it names."""
    from drake_holegrasp.config import flat_settings, setting

    paths = flat_settings(Procedure1Config)
    assert len(paths) == len(set(paths))
    assert paths["max_edge"] == ("grasp", "loops", "max_edge")
    assert paths["time_step"] == ("grasp", "plant", "time_step")
    assert paths["max_hypotheses"] == ("run", "max_hypotheses")
    config = Procedure1Config()
    for name, path in paths.items():
        value = config
        for key in path:
            value = getattr(value, key)
        assert setting(config, name) == value, name
        # and override sets exactly that field
        if isinstance(value, float):
            changed = override(config, **{name: value + 1.0})
            assert setting(changed, name) == value + 1.0, name
    with pytest.raises(TypeError, match="no setting max_edg; its settings are: "):
        override(config, max_edg=0.1)
    with pytest.raises(TypeError, match="set twice"):
        override(config, run=config.run, max_hypotheses=3)


def test_a_setting_reads_the_same_alone_or_in_its_group_and_is_refused_twice(tmp_path):
    from drake_holegrasp.config import ConfigFileError, config_from_dict, load_config

    nested = {"grasp": {"loops": {"max_edge": 0.03}, "plant": {"time_step": 0.004},
                        "controller": {"gain": 0.1}}, "run": {"max_hypotheses": 2}}
    flat = {"max_edge": 0.03, "time_step": 0.004, "controller": {"gain": 0.1},
            "max_hypotheses": 2}
    mixed = {"grasp": {"max_edge": 0.03, "plant": {"time_step": 0.004}},
             "controller": {"gain": 0.1}, "max_hypotheses": 2}
    built = [config_from_dict(doc, Procedure1Config) for doc in (nested, flat, mixed)]
    assert built[0] == built[1] == built[2]
    assert built[0] == override(Procedure1Config(), max_edge=0.03, time_step=0.004,
                                controller=replace(ControllerParams(), gain=0.1),
                                max_hypotheses=2)
    path = tmp_path / "twice.yaml"
    path.write_text("max_edge: 0.03\ngrasp:\n  loops:\n    max_edge: 0.04\n")
    with pytest.raises(ConfigFileError) as err:
        load_config(path, Procedure1Config)
    message = str(err.value)
    assert "\n" not in message and "max_edge is set twice" in message
    assert "grasp.loops.max_edge" in message and "keep one" in message


def test_a_config_file_round_trips_and_the_flags_given_override_it(tmp_path):
    from drake_holegrasp.cli.options import run_config
    from drake_holegrasp.config import load_config, save_config
    from drake_holegrasp.evaluation.protocols import ValidationParams

    config = override(Procedure1Config(), clearance=0.03, max_hypotheses=4, finish="controller",
                      controller=replace(ControllerParams(), gain=0.04),
                      validation=ValidationParams(escape_radius=0.2))
    path = save_config(config, tmp_path / "run.yaml")
    assert load_config(path, Procedure1Config) == config
    # the file, then the options written on the command line on top of it
    argv = ["hypotheses", "cup", "--out", str(tmp_path / "o"), "--config", str(path),
            "--max-time", "9"]
    args = build_parser().parse_args(argv)
    args.given = {"max_time", "out", "config"}
    got = run_config(args, procedure1=True)
    assert got == override(config, max_time=9.0)
    # without a file every flag's value (and default) is the run's
    args = build_parser().parse_args(["hypotheses", "cup", "--out", str(tmp_path / "o")])
    assert run_config(args, procedure1=True) == Procedure1Config()


@pytest.mark.parametrize("text, message", [
    ("clearence: 0.1\n", "unknown setting(s) clearence"),
    ("controller:\n  gian: 1\n", "controller: unknown setting(s) gian"),
    ("[1, 2\n", "not valid YAML"),
    ("- 1\n- 2\n", "expected a mapping"),
])
def test_a_bad_config_file_says_what_is_wrong(tmp_path, text, message):
    from drake_holegrasp.config import ConfigFileError, load_config

    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigFileError, match=message.replace("(", r"\(").replace(")", r"\)")):
        load_config(path)
    with pytest.raises(ConfigFileError, match="cannot read"):
        load_config(tmp_path / "missing.yaml")


def test_the_cli_reads_a_config_file_and_records_it(tmp_path, capsys):
    from drake_holegrasp.cli import main
    from drake_holegrasp.config import save_config
    from drake_holegrasp.objects import SamplingParams

    config = override(GraspConfig(), max_time=0.5, clearance=0.07,
                      sampling=SamplingParams(900, 0.002, 3))
    path = save_config(config, tmp_path / "run.yaml")
    out = tmp_path / "grasp.json"
    assert main(["grasp", "cup", "--segment", "0", "--config", str(path), "--json",
                 str(out), "--seed", "4"]) == 0
    import json

    doc = json.loads(out.read_text())
    recorded = doc["config"]
    assert recorded["simulation"]["max_time"] == 0.5
    assert recorded["planning"]["clearance"] == 0.07
    # the file's sampling, with the seed written on the command line on top
    assert recorded["sampling"] == {"points": 900, "noise": 0.002, "seed": 4,
                                    "points_cap": 40_000}
    assert doc["input"]["points"] == 900 and doc["input"]["seed"] == 4


def _step(params, gamma, jac):
    lower, upper = np.full(10, -10.0), np.full(10, 10.0)
    return jacobian_transpose_step(np.zeros(10), gamma, jac, params, lower=lower, upper=upper)


def test_paper_controller_is_plain_jacobian_transpose():
    rng = np.random.default_rng(0)
    jac = 1e-3 * rng.normal(size=(5, 10))  # small: no clamp acts
    gamma = np.array([0.3, 0.4, 0.02, 0.5, 0.01])
    paper = CONTROLLERS["paper"]
    error = np.array([0.8, 0.8, -0.02, -0.5, -0.01])  # g_t - Gamma, last three goals zero
    np.testing.assert_allclose(_step(paper, gamma, jac), paper.gain * jac.T @ error, atol=1e-15)
    ours = CONTROLLERS["ours"]
    np.testing.assert_allclose(_step(ours, gamma, jac),
                               ours.gain * jac.T @ (np.asarray(ours.weights) * error), atol=1e-15)
    assert paper.tracking_band is None and ours.tracking_band is None
    assert CONTROLLERS["ours-with-band"].tracking_band == (0.02, 0.15)
    # Eq. 5 as printed: g_t = Gamma + (delta, delta, 0, 0, 0), only windings act.
    eq5 = CONTROLLERS["paper-eq5"]
    np.testing.assert_allclose(_step(eq5, gamma, jac),
                               eq5.gain * jac.T @ np.array([0.8, 0.8, 0, 0, 0]), atol=1e-15)


def test_step_clamp_and_its_ablation():
    jac = np.zeros((5, 10))
    jac[0, 0] = 1.0  # a winding gradient of 1 per metre along x
    gamma = np.zeros(5)
    ours = replace(CONTROLLERS["ours"], gain=1.0)
    assert _step(ours, gamma, jac)[0] == pytest.approx(ours.max_translation)
    unclamped = replace(CONTROLLERS["ours-no-clamp"], gain=1.0)
    assert _step(unclamped, gamma, jac)[0] == pytest.approx(0.8)


def test_ablation_rows_each_change_one_thing():
    ours = CONTROLLERS["ours"]
    assert CONTROLLERS["paper"] == replace(ours, weights=(1.0,) * 5)
    assert CONTROLLERS["ours-with-band"] == replace(ours, tracking_band=(0.02, 0.15))
    assert CONTROLLERS["ours-no-clamp"] == replace(ours, clamp=False)


def test_bad_controller_settings_are_named():
    with pytest.raises(ValueError, match="unknown controller 'fast'"):
        controller_params("fast")
    with pytest.raises(ValueError, match="goal must be"):
        ControllerParams(goal="half")
    with pytest.raises(ValueError, match="5 entries"):
        ControllerParams(weights=(1.0, 2.0))
    with pytest.raises(ValueError, match="start_mode must be 'paper' or 'sampled'"):
        override(GraspConfig(), start_mode="random")


def test_every_experiment_starts_from_a_base_config():
    """``holegrasp experiment NAME --config FILE`` hands the file's settings to the
    experiment as ``base``: every experiment takes one."""
    import inspect

    from drake_holegrasp.experiments import ablation, baselines, caging, paper, partial_view

    for run in (paper.cup_scale, paper.five_objects, paper.real_objects,
                partial_view.partial_view_experiment, baselines.baselines_experiment,
                ablation.controller_ablation, caging.benchmark_experiment):
        parameter = inspect.signature(run).parameters.get("base")
        assert parameter is not None and parameter.kind is inspect.Parameter.KEYWORD_ONLY, run
        assert parameter.default is None, run


def test_a_scenario_file_names_its_scenarios_and_refuses_an_unknown_one(tmp_path):
    from drake_holegrasp.config import ConfigFileError, load_config

    path = tmp_path / "scenarios.yaml"
    path.write_text("quick:\n  max_time: 5\n  controller: {gain: 0.1}\nslow: {max_time: 50}\n")
    quick = load_config(path, scenario_name="quick")
    assert quick.simulation.max_time == 5 and quick.controller.gain == 0.1
    assert quick.controller.delta == GraspConfig().controller.delta  # left out: the default
    base = override(GraspConfig(), clearance=0.07)
    assert load_config(path, scenario_name="slow", defaults=base).planning.clearance == 0.07
    with pytest.raises(ConfigFileError, match="no scenario 'fast'; its scenarios are: quick, slow"):
        load_config(path, scenario_name="fast")


def test_the_experiments_scenarios_build_the_methods_and_rows_they_name():
    """The baselines' methods and the ablation's rows, read from the scenarios file, are the
    configs the code built before there was a file."""
    from dataclasses import replace

    from drake_holegrasp.config import straight_finish
    from drake_holegrasp.experiments.ablation import ABLATION_ROWS, row_config
    from drake_holegrasp.experiments.baselines import method_configs
    from drake_holegrasp.grasping.task_map import CONTROLLERS
    from drake_holegrasp.objects.sampling import SamplingParams
    from drake_holegrasp.procedure1.config import PAPER_STEPS_ONLY

    sampling = SamplingParams(1000, 0.0, 2)
    # the method comparisons run the paper's steps only (no grasp search, no grip)
    ours = override(Procedure1Config(), max_hypotheses=3, cage=True, sampling=sampling,
                    **PAPER_STEPS_ONLY)
    topological = replace(ours, finish="controller")
    approach = replace(topological, grasp=straight_finish(topological.grasp))
    assert method_configs(3, True, 5, sampling) == {
        "ours": ours, "topological": topological,
        "paper": override(topological, controller=CONTROLLERS["paper"]),
        "approach-and-close": approach,
        "sampled-power": override(approach, start_mode="sampled", start_seed=5)}
    for row in ABLATION_ROWS:
        assert row_config(row, ours) == override(ours, controller=CONTROLLERS[row],
                                                 finish="controller"), row


@pytest.mark.parametrize("text, message", [
    ('clearance: "x"\n', "clearance must be a finite number >= 0, got 'x'"),
    ('clearance: "5e-2"\n', "a number in quotes is text"),
    ("max_time: [1, 2]\n", "max_time must be a finite number > 0"),
    ("clearance: .nan\n", "clearance must be a finite number"),
    ("max_time: .inf\n", "max_time must be a finite number"),
    ("max_segment: 0\n", "max_segment must be a finite number > 0"),
    ("controller: null\n", "controller must be a mapping of settings, got null"),
    ("max_hypotheses: -5\n", "max_hypotheses must be a whole number >= 1"),
    ("max_hypotheses: true\n", "max_hypotheses must be a whole number"),
    ("time_step: 0\n", "time_step must be a finite number > 0"),
    ("density: -3\n", "density must be a finite number > 0"),
    ("control_period: 0\n", "control_period must be a finite number > 0"),
    ("hypothesis_timeout: 0\n", "hypothesis_timeout must be a finite number > 0"),
    ("validation: {escape_radius: -1}\n", "escape_radius must be a finite number > 0"),
    ('cage: "no"\n', "cage must be true or false, got 'no'"),
    ("footprint: [0.1, 0.1, 0.1]\n", "footprint must be two half-widths"),
    ("max_edge: wide\n", "max_edge must be a length (m) or one of spacing, local, auto"),
    ("contact_model: soft\n", "contact_model must be one of"),
    ("sampling: {seed: 1.5}\n", "seed must be a whole number >= 0"),
    ("max_time: 5\nmax_time: 6\n", "max_time set twice in one mapping"),
    ("scene: {table: .nan}\n", "table must be a finite number"),
    ("a: &x [1, 2]\nfootprint: *x\n", "an alias (*name) at line 2"),
])
def test_every_setting_is_checked_wherever_it_comes_from(tmp_path, text, message):
    """A file's values pass the same checks as Python's: refused in one line that names the
    file, the group and the setting, before any work."""
    from drake_holegrasp.config import ConfigFileError, load_config

    path = tmp_path / "run.yaml"
    path.write_text(text)
    with pytest.raises(ConfigFileError) as err:
        load_config(path, Procedure1Config)
    assert message in str(err.value) and "\n" not in str(err.value)
    assert str(path) in str(err.value)


def test_config_files_read_numbers_as_yaml_1_2_does(tmp_path):
    """5e-2 and 1e1 are numbers (PyYAML's YAML 1.1 reads them as text); 5 stays whole."""
    from drake_holegrasp.config import load_config

    path = tmp_path / "run.yaml"
    path.write_text("clearance: 5e-2\nmax_time: 1e1\nmax_hypotheses: 5\n")
    config = load_config(path, Procedure1Config)
    assert config.grasp.planning.clearance == 0.05
    assert config.grasp.simulation.max_time == 10.0
    assert config.run.max_hypotheses == 5 and isinstance(config.run.max_hypotheses, int)


def test_python_settings_pass_the_same_checks_and_a_coarse_test_step_is_warned(caplog):
    import logging

    from drake_holegrasp.errors import SettingError
    from drake_holegrasp.evaluation.protocols import TEST_TIME_STEP, ValidationParams

    for bad in ({"time_step": 0.0}, {"max_hypotheses": 0}, {"clearance": -0.01},
                {"approach_search": "yes"}, {"density": float("nan")}):
        with pytest.raises(SettingError, match=next(iter(bad))):
            override(Procedure1Config(), **bad)
    with caplog.at_level(logging.WARNING):
        ValidationParams(time_step=TEST_TIME_STEP)
        assert not caplog.records
        ValidationParams(time_step=2 * TEST_TIME_STEP)
    (warning,) = caplog.records
    assert "coarser than" in warning.getMessage() and "escape_load.py" in warning.getMessage()
