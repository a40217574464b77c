"""The Python module `cafes` (python/cafes_module.cpp), run by CTest with the module of the
build tree on PYTHONPATH; CAFES_EXE is the CLI, CAFES_SOURCE_DIR the source root."""
import copy
import json
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

import cafes

SRC = os.environ["CAFES_SOURCE_DIR"]
EXE = os.environ["CAFES_EXE"]
LAB = os.path.join(SRC, "data/rigs/epfl-1.5m.json")
MIXED = os.path.join(SRC, "data/scenarios/mixed-mode-lab.json")
TUNNEL = os.path.join(SRC, "data/greenhouses/tunnel-4x2.json")


def cli(*args):
    """The CLI's document (stdout) for the same request."""
    out = subprocess.run([EXE, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def load(path):
    with open(path) as f:
        return json.load(f)


def mixed_dict():
    """The mixed-mode scenario as a dict; its relative rig path made absolute (a dict has no
    file to be relative to: a relative path is taken from the working directory)."""
    scenario = load(MIXED)
    scenario["rig"] = os.path.join(os.path.dirname(MIXED), scenario["rig"])
    return scenario


def test_sag_gives_the_papers_2_5_mm_on_the_lab_rig():
    d = cafes.sag(LAB, at=[0.643, 0.857])
    assert d["format"] == "cafes.sag/2"
    assert d["max_sag_m"] * 1000 == pytest.approx(2.5, abs=0.05)
    # the same document as the CLI, from a path or the rig given inline
    assert d == cli("sag", LAB, "--at", "0.643,0.857")
    assert cafes.sag(load(LAB), at=[0.643, 0.857]) == d


def test_sag_with_masses_and_payloads_matches_the_cli():
    d = cafes.sag(LAB, at=[0.4, 1.1], masses=[1.4, 2.0], payloads=[0.5, 0])
    assert d["masses_kg"] == [1.4, 2.0] and d["payloads_kg"] == [0.5, 0]
    assert d == cli("sag", LAB, "--at", "0.4,1.1", "--masses", "1.4,2", "--payloads", "0.5,0")


def test_bad_input_raises_input_error_with_the_json_path():
    rig = load(LAB)
    rig["cables"]["pretension_N"] = -1
    with pytest.raises(cafes.InputError) as e:
        cafes.sag(rig, at=[0.5])
    assert e.value.where == "rig: $.cables.pretension_N"
    assert "> 0" in e.value.reason
    assert isinstance(e.value, ValueError)
    with pytest.raises(cafes.InputError) as e:
        cafes.sag(LAB, at=[0.5, 2.0])
    assert e.value.where == "at[1]"
    with pytest.raises(cafes.InputError) as e:
        cafes.sag(LAB, at=[0.5], masses=[40])  # the clamp holds 23.9 N, 40 kg need 84 N
    assert e.value.where == "masses[0]" and "cannot hold" in e.value.reason
    with pytest.raises(cafes.InputError) as e:
        cafes.sag(42, at=[0.5])
    assert e.value.where == "rig"


def test_plan_and_verify_round_trip():
    schedule = cafes.plan(MIXED, time_limit_s=5, seed=1)
    assert schedule["format"] == "cafes.schedule/2"
    assert schedule["status"] in ("optimal", "feasible")
    assert schedule == cli("plan", MIXED, "--time-limit", "5", "--seed", "1", "--quiet")
    verdict = cafes.verify(MIXED, schedule)
    assert verdict["format"] == "cafes.verification/1"
    assert verdict["valid"] and verdict["violations"] == []
    # the verifier is not fooled: a task entry shifted earlier than its CAFE can be there
    bad = copy.deepcopy(schedule)
    entry = next(t for c in bad["cafes"] for t in c["tasks"] if t["start_s"] > 1)
    entry["start_s"] -= 1
    verdict = cafes.verify(mixed_dict(), bad)
    assert not verdict["valid"] and verdict["violations"]


def test_plan_takes_the_clis_search_options():
    # a deterministic work limit: the same document from run to run and from the CLI with the
    # same options (the greenhouse line, where the search is still improving at this effort)
    house = os.path.join(SRC, "data/scenarios/greenhouse-40m.json")
    args = dict(time_limit_s=60, seed=3, effort=0.05, threads=1)
    first = cafes.plan(house, **args)
    assert cafes.plan(house, **args) == first
    assert first == cli("plan", house, "--time-limit", "60", "--seed", "3", "--effort", "0.05", "--threads", "1",
                        "--quiet")
    # another seed searches another stream: another schedule
    assert cafes.plan(house, **{**args, "seed": 4})["cafes"] != first["cafes"]
    # a stagger between clamp-ons is the CLI's --stagger
    staggered = cafes.plan(MIXED, seed=1, stagger_s=1.5, effort=0.05, threads=1)
    assert staggered == cli("plan", MIXED, "--seed", "1", "--stagger", "1.5", "--effort", "0.05", "--threads", "1",
                            "--quiet")
    for key, value, reason in [("threads", 0, "[1, 64]"), ("threads", 1.5, "an integer"), ("effort", -1, "[0, 1e6]"),
                               ("effort", "much", "a number"), ("stagger_s", -0.5, ">= 0"),
                               ("time_limit_s", 0, "> 0"), ("time_limit_s", True, "got bool"),
                               ("seed", -1, "an integer >= 0")]:
        with pytest.raises(cafes.InputError) as e:
            cafes.plan(MIXED, **{key: value})
        assert e.value.where == key and reason in e.value.reason, (key, value, e.value.reason)


def test_plan_refuses_a_payload_no_clamp_can_hold():
    scenario = mixed_dict()
    scenario["tasks"][0]["payload_kg"] = 1e308
    with pytest.raises(cafes.InputError) as e:
        cafes.plan(scenario)
    assert e.value.where == "scenario: $.tasks[0].payload_kg"
    assert "cannot hold" in e.value.reason


def test_a_problem_without_an_answer_raises_infeasible():
    scenario = mixed_dict()
    with open(scenario["rig"]) as f:
        scenario["rig"] = json.load(f)
    scenario["rig"]["drive"]["max_clamped"] = 1  # the crate's crew of 2 must ride together
    with pytest.raises(cafes.Infeasible) as e:
        cafes.plan(scenario)
    assert "crate" in str(e.value) and "max_clamped" in str(e.value)
    assert isinstance(e.value, RuntimeError)


def test_simulate_matches_the_cli_and_checks_its_options(tmp_path):
    schedule = cafes.plan(MIXED, seed=1)
    path = tmp_path / "schedule.json"
    path.write_text(json.dumps(schedule))
    d = cafes.simulate(MIXED, schedule, tail_s=0.5, dt_s=0.05)
    assert d["format"] == "cafes.simulation/2"
    c = cli("simulate", MIXED, str(path), "--tail", "0.5", "--dt", "0.05")
    for doc in (d, c):  # computing time differs from run to run
        del doc["wall_time_s"], doc["real_time_factor"]
    assert d == c
    with pytest.raises(cafes.InputError) as e:
        cafes.simulate(MIXED, schedule, dt_s=0)
    assert e.value.where == "dt_s"
    with pytest.raises(cafes.InputError) as e:
        cafes.simulate(MIXED, schedule, time_step=0.1)
    assert e.value.where == "time_step"


def test_design_matches_the_cli():
    d = cafes.design(TUNNEL)
    assert d["format"] == "cafes.design/3"
    assert d == cli("design", TUNNEL, "--quiet")


def test_scale_matches_the_cli():
    d = cafes.scale(LAB, spans_m=[2, 10], cafe_counts=[1, 2], pretensions_per_cable_N=[300, 600])
    assert d["format"] == "cafes.scale/2"
    assert d == cli("scale", LAB, "--spans", "2,10", "--cafes", "1,2", "--pretensions", "300,600")
    # the paper: 60 kgf per cable keeps two CAFEs on 10 m within 13 mm
    curve = next(c for c in d["curves"] if c["span_m"] == 10 and c["cafes"] == 2)
    assert curve["required_pretension_per_cable_N"] == pytest.approx(588.6, rel=0.01)


def test_the_version_is_the_clis():
    first = subprocess.run([EXE, "--version"], check=True, capture_output=True, text=True).stdout.splitlines()[0]
    assert first == "cafes " + cafes.__version__
    assert cafes.sag(LAB, at=[0.5])["generator"] == "cafes " + cafes.__version__


def test_the_gil_is_released_while_cpp_runs():
    """Another Python thread keeps running while the designer works (with the GIL held it
    would not run at all during the call)."""
    ticks = 0
    done = threading.Event()

    def tick():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    try:
        time.sleep(0.01)
        before = ticks
        cafes.design(os.path.join(SRC, "data/greenhouses/venlo-50x12.json"))
        during = ticks - before
    finally:
        done.set()
        t.join()
    assert during >= 10


def test_ctrl_c_raises_keyboard_interrupt_in_plan_simulate_and_design():
    """SIGINT half a second into a long call ends it with KeyboardInterrupt, not after it has
    run to its end (uninterrupted, on an idle 2-core machine: the plan 30 s, the simulation
    with 8 cable nodes 50 s, the design 2.8 s)."""
    greenhouse = os.path.join(SRC, "data/scenarios/greenhouse-40m.json")
    calls = {  # name: (set-up, the call)
        "plan": ("", f"cafes.plan({greenhouse!r}, time_limit_s=30)"),
        "simulate": (f"s = cafes.plan({greenhouse!r}, time_limit_s=0.5)",
                     f"cafes.simulate({greenhouse!r}, s, cable_nodes=8)"),
        "design": ("", f"cafes.design({os.path.join(SRC, 'data/greenhouses/venlo-50x12.json')!r})"),
    }
    for name, (setup, call) in calls.items():
        program = f"import cafes\n{setup}\nprint('start', flush=True)\n{call}\nprint('finished', flush=True)\n"
        p = subprocess.Popen([sys.executable, "-c", program], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
        assert p.stdout.readline() == "start\n"
        time.sleep(0.5)
        p.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = p.communicate(timeout=60)
        after = time.monotonic() - sent
        assert "finished" not in out, name
        assert err.strip().splitlines()[-1] == "KeyboardInterrupt", (name, err)
        assert after < 10, (name, after)
