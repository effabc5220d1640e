"""The Python API: a RunSpec refuses a bad setting by name, the enums are the
core's words, importing for analysis loads no Drake and no plotting
backend, typed metrics read every committed run, and the engine stops on
Ctrl-C keeping what finished."""

import json
import math
import subprocess
import sys

import pytest

import harness
from harness import REPO_ROOT, Metrics, Mode, Plant, RunSpec, SpecError, Validator, _core
from harness.engine import Interrupted, execute


@pytest.mark.parametrize(
    "kwargs, setting, allowed",
    [
        ({"seed": -1}, "seed", "from 0"),
        ({"seed": True}, "seed", "integer"),
        ({"seed": 1.5}, "seed", "integer"),
        ({"seed": 2**64}, "seed", "from 0"),
        ({"plant_dt": 0.003}, "plant_dt", "divide"),
        ({"plant_dt": math.nan}, "plant_dt", "finite"),
        ({"plant_dt": 1e-5}, "plant_dt", "[0.0001, 0.005]"),
        ({"plant_dt": "0.005"}, "plant_dt", "finite number"),
        ({"mode": "walk"}, "mode", "open-loop, naive, corrected"),
        ({"plant": "soft"}, "plant", "scenario, nominal, rigid"),
        ({"validator": "strict", "mode": "corrected"}, "validator", "paper, full"),
        ({"validator": "full"}, "validator", "corrected mode only"),
        ({"overrides": ["mocap.rate"]}, "overrides", "dotted scenario keys"),
        ({"overrides": {"mocap. rate": 1.0}}, "overrides", "dotted scenario key"),
        ({"overrides": {"": 1.0}}, "overrides", "dotted scenario key"),
        ({"overrides": {"mocap.rate": math.inf}}, "overrides['mocap.rate']", "finite"),
        ({"overrides": {"mocap.rate": None}}, "overrides['mocap.rate']", "a number, a bool, a string"),
        ({"overrides": {"plant.slope_deg": [0.0, math.nan]}}, "overrides['plant.slope_deg']", "finite"),
    ],
)
def test_a_bad_setting_is_refused_by_name(kwargs, setting, allowed):
    with pytest.raises(SpecError) as e:
        RunSpec("straight", **kwargs)
    assert e.value.setting == setting
    assert allowed in e.value.reason
    assert str(e.value).startswith(f"{setting} = ")


def test_a_spec_is_frozen_and_its_words_become_enums():
    spec = RunSpec("paper", "corrected", "rigid", 3, 0.001, "paper", {"mocap.sigma_xy": 0.01, "controller.x": [1, 2]})
    assert spec.mode is Mode.CORRECTED and spec.plant is Plant.RIGID and spec.validator is Validator.PAPER
    assert spec.overrides == (("controller.x", [1, 2]), ("mocap.sigma_xy", 0.01))
    assert spec.settings["controller.correction.validator"] == "paper"
    with pytest.raises(AttributeError):
        spec.seed = 4
    assert RunSpec("paper", overrides={"b.x": 1, "a.y": 2}) == RunSpec("paper", overrides=[("a.y", 2), ("b.x", 1)])


def test_the_enums_are_the_cores_words_and_the_core_says_what_a_mode_reads():
    assert [m.value for m in Mode] == _core.MODES
    assert sorted(v.value for v in Validator) == sorted(_core.VALIDATORS)
    assert not Mode.OPEN_LOOP.reads("mocap.sigma_xy") and Mode.NAIVE.reads("mocap.sigma_xy")
    assert Mode.CORRECTED.reads("controller.correction.max_age")
    assert not Mode.NAIVE.reads("controller.correction.max_age")
    assert all(m.reads("plant.friction") and m.reads("controller.stabilizer.dcm.gain") for m in Mode)


def test_importing_for_analysis_loads_no_drake_and_no_plotting_backend():
    code = (
        "import sys, harness, harness.report.metrics, harness.report.plots, harness.results\n"
        "print(sorted(m for m in ('pydrake', 'matplotlib.pyplot') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=REPO_ROOT)
    assert out.stdout.strip() == "[]"


def _committed_runs():
    for name in ("paper-compare", "paper-late-compare", "paper-ablation"):
        yield from json.loads((REPO_ROOT / "reports" / name / "comparison.json").read_text())["runs"]


def test_typed_metrics_read_every_committed_run_and_write_it_back():
    runs = list(_committed_runs())
    assert len(runs) > 50
    for run in runs:
        m = Metrics.from_json(run["metrics"])
        assert m.to_json() == run["metrics"]
        assert m.final_error.xy_m == run["metrics"]["final_error"]["xy_m"]


def test_typed_metrics_name_a_missing_or_mistyped_field():
    data = next(_committed_runs())["metrics"]
    broken = {**data, "zmp": {k: v for k, v in data["zmp"].items() if k != "p01_margin_m"}}
    with pytest.raises(ValueError, match=r"metrics\.zmp: missing \['p01_margin_m'\]"):
        Metrics.from_json(broken)
    with pytest.raises(ValueError, match=r"metrics\.fell = 'no' must be bool"):
        Metrics.from_json({**data, "fell": "no"})


def test_run_and_execute_refuse_what_is_not_a_spec():
    with pytest.raises(SpecError, match="spec"):
        harness.run("straight")
    with pytest.raises(SpecError, match="specs"):
        harness.execute(["straight"])


def _stop_at_two(n: int) -> int:
    if n == 2:
        raise KeyboardInterrupt
    return n * 10


def test_ctrl_c_stops_the_engine_and_keeps_what_finished():
    seen = []
    with pytest.raises(Interrupted) as e:
        execute([0, 1, 2, 3], _stop_at_two, workers=1, on_result=lambda job, r: seen.append((job, r)))
    assert (e.value.done, e.value.pending) == (2, 2)
    assert seen == [(0, 0), (1, 10)]


def test_the_engine_refuses_bad_settings_by_name():
    for kwargs, setting in [
        ({"workers": 0}, "workers"),
        ({"workers": 2.5}, "workers"),
        ({"engine": "dask"}, "engine"),
        ({"address": "127.0.0.1:1"}, "address"),
    ]:
        with pytest.raises(SpecError) as e:
            execute([1], abs, **kwargs)
        assert e.value.setting == setting


def test_sim_options_refuse_a_bad_stop_or_offset_by_name():
    from harness.sim.cosim import SimOptions

    for kwargs, setting in [
        ({"until_s": 0.0}, "until_s"),
        ({"until_s": math.nan}, "until_s"),
        ({"until_s": "5"}, "until_s"),
        ({"initial_offset": (0.1, 0.0)}, "initial_offset"),
        ({"initial_offset": (0.1, 0.0, math.inf)}, "initial_offset"),
        ({"initial_offset": "0,0,0"}, "initial_offset"),
    ]:
        with pytest.raises(SpecError) as e:
            SimOptions(**kwargs)
        assert e.value.setting == setting
    assert SimOptions(until_s=2, initial_offset=[0.1, 0.0, 0.05]).until_s == 2


def test_specs_with_lists_and_tables_hash_and_compare_by_value():
    pushes = [{"time": 1.0, "duration": 0.1, "force": [0.0, 10.0, 0.0]}]
    a = RunSpec("straight", overrides={"plant.pushes": pushes, "plant.slope_deg": [0.5, 0.0]})
    b = RunSpec("straight", overrides={"plant.slope_deg": [0.5, 0.0], "plant.pushes": pushes})
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert {a, RunSpec("straight", overrides={"plant.slope_deg": [0.6, 0.0]})} != {a}
    with pytest.raises(SpecError, match="a table's keys must be strings"):
        RunSpec("straight", overrides={"plant.pushes": [{1: 2.0}]})


def test_a_name_matplotlib_would_read_as_math_is_drawn_as_written(tmp_path):
    path = tmp_path / "math.toml"
    path.write_text('name = "$\\\\undefined$"\n[path]\nwaypoints = [[0.0, 0.0], [0.4, 0.0]]\nstep_length = 0.2\n')
    from harness.report import plots

    result = harness.run(RunSpec(path, plant="nominal"), until_s=1.0)
    for plot in (plots.drift_plot, plots.path_plot):
        fig = plot(result.record, tmp_path / f"{plot.__name__}.png")
        title = fig.texts[0].get_text() if fig.texts else fig.axes[0].get_title()
        assert "$\\undefined$" in title
        assert (tmp_path / f"{plot.__name__}.png").stat().st_size > 1000


def test_a_port_that_is_open_but_not_ray_is_refused_in_seconds():
    import socket
    import threading
    import time

    from harness.engine import RAY_CONNECT_TIMEOUT_S, check_ray_address

    for reply in (b"", b"HTTP/1.1 400 Bad Request\r\n\r\n"):
        server = socket.create_server(("127.0.0.1", 0))
        port = server.getsockname()[1]

        def answer(server=server, reply=reply):
            conn, _ = server.accept()
            conn.recv(64)
            conn.sendall(reply)
            if not reply:
                time.sleep(RAY_CONNECT_TIMEOUT_S + 1)  # says nothing: the read times out
            conn.close()

        threading.Thread(target=answer, daemon=True).start()
        t0 = time.monotonic()
        with pytest.raises(SpecError) as e:
            check_ray_address(f"127.0.0.1:{port}")
        assert e.value.setting == "address" and time.monotonic() - t0 < RAY_CONNECT_TIMEOUT_S + 2
        server.close()


@pytest.mark.walk
def test_decisions_carry_a_verdict_and_its_word_and_each_applied_one_is_drawn():
    from harness._core import Verdict
    from harness.sim import cosim

    # `paper`'s first correction is applied at 17.6 s (seed 0).
    world = cosim.prepare(RunSpec("paper", mode="corrected"))
    sim = cosim.CoSimulation(world, cosim.SimOptions(record_bodies=False, until_s=18.0))
    sim.run()
    record, decisions = sim.record(), sim.ctrl.decisions()
    applied = [d for d in decisions if d.verdict == Verdict.APPLIED]
    assert applied and all(d.reason == "applied" for d in applied)
    assert [d.as_dict()["verdict"] for d in decisions] == [d.reason for d in decisions]
    assert {d.reason for d in decisions if d.verdict != Verdict.APPLIED} <= {
        "not-double-support",
        "in-progress",
        "no-estimate",
        "within-deadband",
        "withdrawn",
        "rejected-by-validator",
    }
    withdrawn = [d for d in decisions if d.verdict == Verdict.WITHDRAWN]
    assert len(record.plan_footsteps) == len(applied) + len(withdrawn)


def test_importing_every_module_leaves_the_api_functions_in_place():
    """A submodule named like an API function replaces it on import
    (`import harness.run` would make `harness.run` a module)."""
    import importlib
    import pkgutil

    for info in pkgutil.walk_packages(harness.__path__, "harness."):
        if info.name not in ("harness.__main__",):
            importlib.import_module(info.name)
    assert callable(harness.run) and callable(harness.execute)
    assert all(not isinstance(getattr(harness, n), type(harness)) for n in harness.__all__)
