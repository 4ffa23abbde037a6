"""Campaigns (``ringclimb soak``, ``ringclimb sweep``): the spec files, the records, the run
hosts' retries, resuming, and the same records whether the runs go one after the other, to two
local workers or to a Dask cluster."""

from __future__ import annotations

import dataclasses
import json
import os
import re
import sys
import time
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from ringclimb.cli import main as cli_main
from ringclimb.hil.campaign.campaign import Campaign, run_campaign, without_execution
from ringclimb.hil.campaign.execute import CampaignError, Job, LocalExecutor
from ringclimb.hil.campaign.runs import scenario_toml
from ringclimb.hil.campaign.soak import SoakCampaign, load_soak_spec
from ringclimb.hil.campaign.spec import SpecError, load_spec
from ringclimb.hil.campaign.store import RecordStore, json_field
from ringclimb.hil.sim.faults import FAULT_KINDS
from ringclimb.hil.sim.scenario import list_scenarios, load_scenario, scenario_from_dict
from ringclimb.hil.sim.simulation import Simulation
from ringclimb.hil.sim.soak import draw

TESTS = Path(__file__).resolve().parent


def host_env() -> dict[str, str]:
    """The run hosts of these tests import tests/campaign_tasks.py."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(TESTS), env.get("PYTHONPATH")) if p)
    return env


class Tasks(Campaign):
    """A campaign of miniature tasks (tests/campaign_tasks.py), one per run."""

    kind = "tasks"

    def __init__(self, tasks: list[str], scratch: Path, budget_s: float = 60.0) -> None:
        self.tasks, self.scratch, self.budget_s = tasks, scratch, budget_s

    @property
    def total(self) -> int:
        return len(self.tasks)

    def definition(self) -> dict[str, Any]:
        return {"tasks": self.tasks}

    def jobs(self, skip: set[int], colocate: bool) -> Iterator[Job]:
        for k, t in enumerate(self.tasks):
            if k not in skip:
                yield Job(k, f"campaign_tasks:{t}", {"run": k, "dir": str(self.scratch)},
                          self.budget_s, {"task": t})

    def judge(self, inputs: dict[str, Any], report: dict[str, Any]) -> dict[str, Any]:
        return {"ok": True}


def local(workers: int) -> LocalExecutor:
    return LocalExecutor(workers, env=host_env(), preload=())


def calls(scratch: Path, run: int) -> int:
    return len(list(scratch.glob(f"ran-{run}-*")))


# ------------------------------------------------------------------------------- run hosts


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return True
    return state == "Z"


@pytest.mark.slow
def test_a_run_that_crashes_hangs_or_raises_is_tried_once_more_then_recorded_as_an_error(
        tmp_path: Path) -> None:
    tasks = ["echo", "flaky", "crash", "hang", "boom", "echo"]
    records = run_campaign(Tasks(tasks, tmp_path, budget_s=1.0), lambda: local(2),
                           tmp_path / "out", progress=False)
    assert [r["status"] for r in records] == ["ok", "ok", "error", "error", "error", "ok"]
    assert [r["attempts"] for r in records] == [1, 2, 2, 2, 2, 1]
    assert records[1]["value"] == 10  # the second try's answer
    assert records[2]["error"] == "its worker process died (exit code 3)"
    assert records[3]["error"] == "hung: no result within its time budget of 1 s"
    assert records[4]["error"].startswith("raised ValueError: boom in run 4 (at "
                                          "campaign_tasks.py:")
    assert records[4]["task"] == "boom"  # an error keeps the run's inputs
    # the hung run's child process (as a run's firmware nodes) ended with its host, both times
    children = [int(p.name.rsplit("-", 1)[1]) for p in tmp_path.glob("child-3-*")]
    assert len(children) == 2
    deadline = time.monotonic() + 30.0
    while not all(_gone(pid) for pid in children):
        assert time.monotonic() < deadline, "a hung run's process outlived its host"
        time.sleep(0.05)
    # the scenario-less tasks leave no run files; the folder holds the records and the log
    assert (tmp_path / "out" / "records.parquet").exists()
    assert RecordStore(tmp_path / "out").read() == records


def test_resume_skips_what_is_done_and_runs_the_errors_again(tmp_path: Path) -> None:
    out = tmp_path / "out"
    c = Tasks(["echo", "fails_twice", "echo", "echo"], tmp_path)
    first = run_campaign(c, lambda: local(1), out, progress=False)
    assert [r["status"] for r in first] == ["ok", "error", "ok", "ok"]
    err = first[1]["error"]
    assert err.startswith("try 1: raised RuntimeError: not yet (1) (at campaign_tasks.py:")
    assert "; try 2: raised RuntimeError: not yet (2) (at campaign_tasks.py:" in err
    # a stop after two runs: the folder holds a part with runs 0 and 1 only
    store = RecordStore(out)
    store.compacted.unlink()
    for r in first[:2]:
        store.add(r)
    store.flush()
    with pytest.raises(CampaignError, match="already holds a tasks campaign: add --resume"):
        run_campaign(c, lambda: local(1), out, progress=False)
    with pytest.raises(CampaignError, match="holds another campaign"):
        run_campaign(Tasks(["echo"], tmp_path), lambda: local(1), out, resume=True,
                     progress=False)
    second = run_campaign(c, lambda: local(1), out, resume=True, progress=False)
    assert [r["status"] for r in second] == ["ok"] * 4
    # run 0 was recorded: not run again; run 1 ran (and worked) in the resume only; runs 2 and
    # 3 were not recorded before the stop: run again
    assert [calls(tmp_path, k) for k in range(4)] == [1, 1, 2, 2]
    assert without_execution(second[0]) == without_execution(first[0])
    assert RecordStore(out).read() == second
    assert not (out / "records").exists()  # the parts joined into records.parquet


# ------------------------------------------------------------------------------- records


@pytest.mark.parametrize("parquet", [True, False], ids=["parquet", "csv"])
def test_records_keep_their_values_and_a_run_counts_as_its_last_record(
        tmp_path: Path, parquet: bool) -> None:
    store = RecordStore(tmp_path, parquet=parquet)
    store.add({"run": 0, "status": "error", "ok": False, "error": "hung", "x": None})
    store.flush()
    store.add({"run": 1, "status": "ok", "ok": True, "max_mm": 3.25, "n": 7,
               "checks": {"a": True}, "faults": [{"kind": "bump", "at_s": 1.5}], "name": "t-1"})
    store.add({"run": 0, "status": "ok", "ok": True, "max_mm": float("inf"), "n": 0})
    store.flush()
    assert len(list((tmp_path / "records").iterdir())) == 2
    got = RecordStore(tmp_path).read()  # the format found in the folder
    assert [r["run"] for r in got] == [0, 1]
    assert got[0]["status"] == "ok" and got[0]["max_mm"] == float("inf")
    assert got[1]["max_mm"] == 3.25 and got[1]["n"] == 7 and got[1]["ok"] is True
    assert got[1]["name"] == "t-1" and got[1].get("error") is None
    assert json_field(got[1], "faults") == [{"kind": "bump", "at_s": 1.5}]
    assert json_field(got[1], "checks") == {"a": True}
    path = RecordStore(tmp_path).compact()
    assert path.name == ("records.parquet" if parquet else "records.csv")
    assert not (tmp_path / "records").exists()
    assert RecordStore(tmp_path).read() == got


# ------------------------------------------------------------------------------- scenarios


def test_a_runs_scenario_file_loads_as_the_scenario_the_campaign_ran() -> None:
    scenarios = [load_scenario(n) for n in list_scenarios()] + list(draw(12, 1))
    tuned = scenarios[0]
    scenarios.append(dataclasses.replace(tuned, control=dataclasses.replace(
        tuned.control, firmware={"centring_deadband_um": 300, "peer_timeout_ms": 400})))
    assert any(sc.faults for sc in scenarios) and any(sc.control.firmware for sc in scenarios)
    for sc in scenarios:
        back = scenario_from_dict(tomllib.loads(scenario_toml(sc, "a header\nline two")))
        # a drawn fault carries every key; its kind reads only its own (the rest stay default)
        faults = tuple(dataclasses.replace(f, **{
            k.name: getattr(b, k.name) for k in dataclasses.fields(f)
            if k.init and k.name not in FAULT_KINDS[f.kind].allowed_keys})
            for f, b in zip(sc.faults, back.faults, strict=True))
        assert dataclasses.replace(back, path=None) == dataclasses.replace(
            sc, path=None, faults=faults), sc.name


def test_the_soaks_runs_are_the_same_whichever_are_run() -> None:
    full = list(draw(5, 3))
    jobs = list(SoakCampaign(5, 3).jobs({1, 3}, colocate=False))
    assert [j.run for j in jobs] == [0, 2, 4]
    assert [j.payload.scenario for j in jobs] == [full[0], full[2], full[4]]
    assert all(j.payload.auto_resume and not j.payload.colocate for j in jobs)
    assert jobs[1].inputs["fault_kinds"] == ",".join(f.kind for f in full[2].faults)


# ------------------------------------------------------------------------------- specs

SPEC_OK = """
[sweep]
scenarios = ["straight_tube", "bend_30deg"]
seeds = {first = 4, count = 3}
height_mm = 80.0

[sensors]
noise_mm = [0.5, 1.5]

[control]
centring = ["beam", "paper"]

[firmware]
centring_deadband_um = [0, 400]
"""


def test_a_sweep_is_the_cross_product_of_its_lists_and_a_sample_draws_from_it(
        tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(SPEC_OK)
    spec = load_spec(tmp_path / "s.toml")
    assert spec.total == spec.product == 2 * 3 * 2 * 2 * 2
    first = spec.inputs(0)
    assert first == {"scenario": "straight_tube", "seed": 4, "sensors.noise_mm": 0.5,
                     "control.centring": "beam", "firmware.centring_deadband_um": 0}
    last = spec.inputs(spec.product - 1)
    assert last == {"scenario": "bend_30deg", "seed": 6, "sensors.noise_mm": 1.5,
                    "control.centring": "paper", "firmware.centring_deadband_um": 400}
    sc = spec.build(spec.product - 1, 47)
    assert sc.name == "bend_30deg-run00047" and sc.seed == 6
    assert sc.sensors.noise_mm == 1.5 and sc.control.centring == "paper"
    assert sc.control.firmware == {"centring_deadband_um": 400}
    assert max(c.mm for c in sc.commands) == 80.0 and sc.expect.min_ascent_share is None
    (tmp_path / "t.toml").write_text(SPEC_OK.replace("height_mm", "sample = 5\nheight_mm"))
    sampled = load_spec(tmp_path / "t.toml")
    assert sampled.total == 5
    picks = list(sampled.indices())
    assert picks == sorted(set(picks)) and len(picks) == 5
    assert picks == list(load_spec(tmp_path / "t.toml").indices())  # the same draw each time


BAD_SPECS = [
    ("[sweeps]\nscenarios = ['straight_tube']\n", "unknown table [sweeps]"),
    ("[sweep]\nscenario = ['straight_tube']\n", "[sweep] unknown key 'scenario'"),
    ("[sweep]\nseeds = [1]\n", "[sweep] missing required key 'scenarios'"),
    ("[sweep]\nscenarios = []\n", "[sweep] scenarios is empty"),
    ("[sweep]\nscenarios = ['no_such']\n", "unknown scenario 'no_such'"),
    ("[sweep]\nscenarios = ['straight_tube']\nseeds = [1, 1]\n",
     "[sweep] seeds lists 1 more than once"),
    ("[sweep]\nscenarios = ['straight_tube']\nseeds = [-2]\n", "[sweep] seeds must be integers"),
    ("[sweep]\nscenarios = ['straight_tube']\nheight_mm = '1m'\n", "[sweep] height_mm must be"),
    ("[sweep]\nscenarios = ['straight_tube']\nsample = 3\n",
     "[sweep] sample = 3 exceeds the 1 runs of the product"),
    ("[sweep]\nscenarios = ['straight_tube']\n[sensors]\nnoise_mm = 1.0\n",
     "[sensors] noise_mm must be an array of the values to sweep"),
    ("[sweep]\nscenarios = ['straight_tube']\n[sensors]\nnoise_mm = []\n",
     "[sensors] noise_mm is empty"),
    ("[sweep]\nscenarios = ['straight_tube']\n[sensors]\nnoise_mm = [-1.0]\n",
     "[sensors] noise_mm = -1.0 with scenario straight_tube: [sensors] noise_mm = -1.0 is out "
     "of range"),
    ("[sweep]\nscenarios = ['straight_tube']\n[sensors]\nnoise_mm = ['a']\n",
     "[sensors] noise_mm must be a number"),
    ("[sweep]\nscenarios = ['straight_tube']\n[control]\nstepmm = [20.0]\n",
     "[control] stepmm: unknown key; allowed keys: adaptive, centring"),
    ("[sweep]\nscenarios = ['straight_tube']\n[firmware]\nnope_um = [1]\n",
     "[firmware] nope_um: unknown node parameter"),
    ("[sweep]\nscenarios = ['straight_tube']\n[firmware]\nstep_um = [1]\n",
     "[firmware] step_um = 1 is out of range"),
    ("[sweep]\nscenarios = ['straight_tube']\n[firmware]\nstep_um = [2.5]\n",
     "[firmware] step_um values must be integers"),
    ("[sweep]\nscenarios = ['straight_tube', 'palm_trunk']\n[structure]\nbow_m = [0.1]\n",
     "[structure] bow_m: not a parameter of straight_tube.toml's structure"),
    ("[sweep]\nscenarios = ['straight_tube']\n[structure]\nradius_m = [0.3]\n",
     "[structure] radius_m = 0.3 with scenario straight_tube: structure the robot cannot clamp"),
    ("[sweep\n", "not valid TOML"),
]


@pytest.mark.parametrize(("text", "message"), BAD_SPECS, ids=[m for _, m in BAD_SPECS])
def test_a_bad_sweep_spec_is_refused_with_its_table_key_and_reason(
        tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(SpecError) as exc:
        load_spec(path)
    assert str(exc.value).startswith(f"{path}: ")
    assert message in str(exc.value)


def test_the_shipped_campaigns_load() -> None:
    specs = sorted((TESTS.parent / "hil" / "campaigns").glob("*.toml"))
    kinds = {}
    for path in specs:
        if "[soak]" in path.read_text():
            kinds[path.name] = load_soak_spec(path).runs
        else:
            kinds[path.name] = load_spec(path).total
    assert kinds["soak-20k.toml"] == 20_000
    assert len(kinds) >= 2 and all(n > 0 for n in kinds.values())


@pytest.mark.parametrize(("text", "message"), [
    ("[soak]\nruns = 0\n", "[soak] runs must be an integer ≥ 1, got 0"),
    ("[soak]\nrun = 5\n", "[soak] unknown key 'run'; allowed keys: description, runs"),
    ("[soak]\nbudget_s = 'long'\n", "[soak] budget_s must be a number > 0"),
    ("[sweep]\nscenarios = []\n", "unknown table [sweep]; a soak spec has [soak] only"),
])
def test_a_bad_soak_spec_is_refused_with_its_table_key_and_reason(
        tmp_path: Path, text: str, message: str) -> None:
    (tmp_path / "soak.toml").write_text(text)
    with pytest.raises(CampaignError, match=re.escape(message)):
        load_soak_spec(tmp_path / "soak.toml")


def test_the_command_refuses_a_bad_spec_in_one_line(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "bad.toml").write_text("[sweep]\nscenarios = ['straight_tube']\n[robot]\n"
                                       "leg_min_um = 1\n")
    assert cli_main(["sweep", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("ringclimb sweep: ")
    assert "[robot] leg_min_um must be an array" in err


def test_dask_without_the_extra_is_a_one_line_error_naming_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setitem(sys.modules, "distributed", None)  # as if not installed
    rc = cli_main(["soak", "--runs", "2", "--dask", "tcp://127.0.0.1:9", "--out",
                   str(tmp_path / "o"), "--quiet"])
    err = capsys.readouterr().err
    assert rc == 2
    assert err == ("ringclimb soak: --dask needs Dask's distributed scheduler, which is not "
                   "installed: pip install 'ringclimb[campaign]'\n")
    assert not (tmp_path / "o" / "campaign.json").exists()  # nothing started


# ------------------------------------------------------------------------------- in the loop

FAULTY = """
[scenario]
description = "straight tube, a spiking sensor and a lossy bus"
seed = 3

[structure]
kind = "straight_tube"
radius_m = 0.15
length_m = 3.0

[[commands]]
command = "climb"
mm = 1000.0
at_s = 0.5

[[commands]]
command = "home"
after = "previous_done"
at_s = 1.0

[[faults]]
kind = "sensor_spike"
at_s = 2.0
duration_s = 10.0
ring = "B"
sensor = 2
rate = 0.2
magnitude_mm = 40.0

[[faults]]
kind = "frame_loss"
at_s = 6.0
duration_s = 4.0
rate = 0.1

[expect]
reach_mm = 1000.0
home_error_max_mm = 2.0
"""

SWEEP = """
[sweep]
description = "4 short runs"
scenarios = ["straight_tube", "faulty.toml"]
seeds = [1, 2]
height_mm = 60.0
"""


@pytest.mark.climb
def test_a_sweep_gives_the_same_records_in_sequence_on_two_workers_and_on_a_dask_cluster(
        tmp_path: Path, ringfw: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from distributed import LocalCluster

    from ringclimb.hil.campaign.cluster import DaskExecutor
    from ringclimb.hil.campaign.sweep import sweep

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    monkeypatch.setenv("PYTHONPATH", host_env()["PYTHONPATH"])  # the workers' hosts: the tasks
    (tmp_path / "faulty.toml").write_text(FAULTY)
    (tmp_path / "s.toml").write_text(SWEEP)
    spec = load_spec(tmp_path / "s.toml")
    assert spec.total == 4
    seq, _ = sweep(spec, LocalExecutor(1), tmp_path / "seq", progress=False)
    two, _ = sweep(spec, LocalExecutor(2), tmp_path / "two", progress=False)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}) as cluster:
        on_dask, summary = sweep(spec, DaskExecutor(cluster.scheduler_address),
                                 tmp_path / "dask", progress=False)
        # a run that crashes or hangs on a worker: tried again, then an error; the worker goes on
        scratch = tmp_path / "scratch"
        scratch.mkdir()
        tasks = run_campaign(Tasks(["crash", "hang", "echo"], scratch, budget_s=1.5),
                             lambda: DaskExecutor(cluster.scheduler_address), progress=False)
    assert [r["status"] for r in seq] == ["ok"] * 4, [r["error"] for r in seq]
    assert [r["name"] for r in seq] == ["straight_tube-run00000", "straight_tube-run00001",
                                        "faulty-run00002", "faulty-run00003"]
    assert [r["seed"] for r in seq] == [1, 2, 1, 2]
    injected = [len(json_field(r, "faults_injected")) for r in seq]
    assert injected[:2] == [0, 0] and min(injected[2:]) > 0  # the faults were there
    assert {r["worker"] for r in two} == {"worker1", "worker2"}
    assert all(str(r["worker"]).startswith("tcp://127.0.0.1:") for r in on_dask)
    base = [without_execution(r) for r in seq]
    assert [without_execution(r) for r in two] == base
    assert [without_execution(r) for r in on_dask] == base
    assert summary["runs"] == 4 and summary["errors"] == 0
    assert [(r["status"], r["attempts"]) for r in tasks] == [("error", 2), ("error", 2), ("ok", 1)]
    assert tasks[0]["error"] == "its worker process died (exit code 3)"
    assert tasks[1]["error"] == "hung: no result within its time budget of 1.5 s"
    assert [v["value"] for v in summary["by"]["scenario"]] == ["faulty", "straight_tube"]
    # the worst run, alone as `ringclimb sim FILE` runs it: the report the sweep recorded
    worst = summary["worst_runs"][0]
    rerun = worst["rerun"].split()
    assert rerun[:2] == ["ringclimb", "sim"] and len(rerun) == 3
    report = Simulation(load_scenario(rerun[2]), None, progress=False).run().report
    rec = next(r for r in seq if r["run"] == worst["run"])
    for key in ("result", "reached_height_mm", "max_centring_error_mm", "intervals",
                "sim_time_s", "returned_home_error_mm", "faults_injected", "checks"):
        assert report[key] == json_field(rec, key), key


@pytest.mark.climb
def test_ringclimb_soak_on_two_workers_records_every_run_and_sums_them_up(
        tmp_path: Path, ringfw: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    out = tmp_path / "soak"
    rc = cli_main(["soak", "--runs", "2", "--seed", "11", "--workers", "2", "--out", str(out),
                   "--quiet"])
    printed = json.loads(capsys.readouterr().out)
    assert printed == json.loads((out / "soak.json").read_text())
    assert printed["runs"] == 2 and printed["errors"] == 0 and printed["faults_injected"] >= 2
    assert rc == (0 if printed["ok_share"] >= 0.99 and printed["falls"] == 0 else 1)
    records = RecordStore(out).read()
    drawn = list(draw(2, 11))
    assert [r["name"] for r in records] == [sc.name for sc in drawn]
    assert [json_field(r, "faults") for r in records] == [
        [dataclasses.asdict(f) for f in sc.faults] for sc in drawn]
    assert all(r["outcome"] in ("reached", "stopped_safely", "unrecovered") for r in records)
    summary = json.loads((out / "summary.json").read_text())
    kinds = {f.kind for sc in drawn for f in sc.faults}
    assert {v["value"] for v in summary["by"]["fault_kind"]} == kinds
    assert "## By `scenario`" in (out / "summary.md").read_text()
    worst = summary["worst_runs"][0]
    assert worst["rerun"].endswith(" --auto-resume")
    assert Path(worst["rerun"].split()[2]).exists()
