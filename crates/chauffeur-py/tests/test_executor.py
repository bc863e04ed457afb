"""Studies on an executor: the shards as tasks (a process pool, a Dask cluster), the same
results file as ``chauffeur sweep`` to the byte, resumable by shard."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing

import pytest

import pursuit
from conftest import run_cli


def study(count: int) -> str:
    """Stage 1 (the kinematic pursuer, cheap runs: a 101² game and a 10-ms control period, about
    half a millisecond a run) from `count` seeded evader starts, over two evader speeds."""
    return f"""\
base = "classical"
[[vary]]
key = "numerics.control_period"
values = [0.01]
[[vary]]
key = "numerics.plant_step"
values = [0.01]
[[vary]]
key = "solver.nodes"
values = [101]
[[vary]]
key = "evader.speed"
values = [0.4, 0.5]
[[vary]]
key = "start.evader"
random = {{ count = {count}, seed = 11, low = [-4.0, -4.0], high = [4.0, 4.0] }}
"""


def program_results(cli, tmp_path, text: str) -> bytes:
    (tmp_path / "study.toml").write_text(text)
    run_cli(cli, "sweep", "study.toml", "--out", "sweep", cwd=tmp_path)
    return (tmp_path / "sweep" / "results.csv").read_bytes()


def test_a_process_pool_gives_the_program_s_results_file_and_resumes_by_shard(cli, tmp_path):
    text = study(20)
    program = program_results(cli, tmp_path, text)
    out = tmp_path / "pool.csv"
    seen = []
    # Spawned workers (as a cluster's are): each imports the installed package afresh.
    with cf.ProcessPoolExecutor(max_workers=2, mp_context=multiprocessing.get_context("spawn")) as pool:
        cols = pursuit.run_study(
            text, executor=pool, shards=7, checkpoint=tmp_path / "ck", results_csv=out, progress=lambda d, t: seen.append((d, t))
        )
    assert out.read_bytes() == program
    assert len(cols["index"]) == 40 and list(cols["index"]) == sorted(cols["index"])
    assert seen[-1] == (7, 7)
    # Resumable: every shard is kept, so a second call runs none of them (an executor that
    # refuses every task proves it) and gives the same file.
    kept = sorted(p.name for p in (tmp_path / "ck").iterdir())
    assert len(kept) == 7

    class Refuses(cf.Executor):
        def submit(self, *args, **kwargs):
            raise AssertionError("a kept shard was run again")

    again = tmp_path / "again.csv"
    pursuit.run_study(text, executor=Refuses(), shards=7, checkpoint=tmp_path / "ck", results_csv=again)
    assert again.read_bytes() == program
    # The local run writes the same bytes too.
    local = tmp_path / "local.csv"
    pursuit.run_study(text, results_csv=local)
    assert local.read_bytes() == program


def test_a_dask_cluster_of_two_workers_runs_two_thousand_runs_as_the_program_does(cli, tmp_path):
    distributed = pytest.importorskip("distributed", reason="Dask is an optional extra: pip install 'chauffeur-pursuit[dask]'")
    text = study(1000)
    program = program_results(cli, tmp_path, text)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            out = tmp_path / "dask.csv"
            pursuit.run_study(text, executor=client.get_executor(), shards=8, results_csv=out)
    assert out.read_bytes() == program
    assert program.count(b"\n") == 2001


def test_a_bad_shard_count_is_refused_by_name():
    with cf.ThreadPoolExecutor(1) as pool:
        with pytest.raises(pursuit.ScenarioError) as e:
            pursuit.run_study(study(2), executor=pool, shards=0)
    assert e.value.key == "shards"
    # Shards and a checkpoint belong to an executor: without one they are refused, not ignored.
    with pytest.raises(pursuit.ScenarioError) as e:
        pursuit.run_study(study(2), checkpoint="ck")
    assert e.value.key == "checkpoint"
