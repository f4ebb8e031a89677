"""The Ray backend against a real local Ray cluster (num_cpus=2): its rows must be
identical to the thread backend's for the same seeds. Skipped without the extra
(pip install '.[ray]')."""

from __future__ import annotations

import pytest

ray = pytest.importorskip("ray", reason="needs the ray extra: pip install 'marl_ik_cpp[ray]'")

import marl_ik_cpp as mik  # noqa: E402
from marl_ik_cpp import backends  # noqa: E402
from marl_ik_cpp import experiment as ex  # noqa: E402

# Ray and its dependencies may warn about their own deprecations; those are not ours.
pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.filterwarnings("ignore::FutureWarning")]


@pytest.fixture(scope="module")
def cluster():
    # address="local": always a new local cluster, never one found on the machine
    ray.init(address="local", num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        yield ray
    finally:
        ray.shutdown()


def _fast(cfg: mik.SolverConfig) -> mik.SolverConfig:
    return cfg.replace(episodes=40)


def test_ray_rows_equal_thread_rows_planar(cluster):
    kw = {"n": 6, "runs": 2, "config": _fast(mik.SolverConfig.paper_planar()), "seed": 5, "progress": False}
    threads = ex.repeatability("planar", backend="threads", threads=2, **kw)
    on_ray = ex.repeatability("planar", backend="ray", **kw)
    assert on_ray.rows == threads.rows
    assert on_ray.summary == threads.summary


def test_ray_rows_equal_thread_rows_ablation_and_baxter(cluster):
    kw = {"goals": 3, "runs": 1, "config": _fast(mik.SolverConfig.paper_planar()), "progress": False}
    assert ex.ablation("planar", backend="ray", **kw).rows == ex.ablation("planar", backend="threads", **kw).rows
    kw = {"n": 2, "config": mik.SolverConfig.paper_baxter().replace(episodes=10), "progress": False}
    assert (ex.workspace_sweep("baxter", backend="ray", **kw).rows
            == ex.workspace_sweep("baxter", backend="threads", **kw).rows)


def test_ray_rows_equal_thread_rows_miscalibration(cluster):
    pytest.importorskip("cmaes", reason="needs cmaes, the peers extra: pip install 'marl_ik_cpp[peers]'")
    from marl_ik_cpp.experiment import miscalibration as mc

    kw = {"perturbations": (0.05,), "n": 2, "draws": 1, "progress": False}
    threads = mc.miscalibration(**kw, threads=2)
    on_ray = mc.miscalibration(**kw, backend="ray")
    assert on_ray.rows == threads.rows  # every solver: ours, the model-based ones, CMA-ES
    assert on_ray.summary == threads.summary


def test_ray_rows_equal_thread_rows_carryover(cluster):
    # a sequence is one Ray task; the per-target solves and the peers are batched as usual
    peers = ("nelder_mead",) if __import__("importlib").util.find_spec("scipy") else ()
    kw = {"n": 9, "peers": peers, "progress": False}
    assert ex.many_targets("planar", backend="ray", **kw).rows == ex.many_targets("planar", threads=2, **kw).rows
    kw = {"n": 3, "peers": (), "progress": False}
    assert ex.many_joints((6,), backend="ray", **kw).rows == ex.many_joints((6,), threads=2, **kw).rows


def test_ray_uses_the_running_cluster_and_leaves_it_running(cluster):
    assert ray.is_initialized()
    backends.ray_init()  # already initialised: used as it is
    backends.ray_shutdown()  # not started by marl_ik_cpp: left alone
    assert ray.is_initialized()
    assert ray.cluster_resources().get("CPU") == 2
