"""Scale-out: every sweep returns exactly the serial result on process pools and dask."""

from __future__ import annotations

import subprocess
import sys
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

import smithpred as sp
from smithpred.analysis.sweep import chunk_slices, run_chunks

K = np.linspace(1.0, 60.0, 13)
TD = np.linspace(0.0, 0.55, 11)


@pytest.fixture(scope="module")
def pool():
    with ProcessPoolExecutor(2) as executor:
        yield executor


def test_vm_map_in_processes_equals_serial(pool, cv_233, arm):
    serial = sp.vector_margin_map(cv_233, arm, K=K, Td=TD)
    parallel = sp.vector_margin_map(cv_233, arm, K=K, Td=TD, executor=pool)
    np.testing.assert_array_equal(parallel.vm, serial.vm)
    np.testing.assert_array_equal(parallel.stable, serial.stable)
    chunked = sp.vector_margin_map(cv_233, arm, K=K, Td=TD, chunks=5)
    np.testing.assert_array_equal(chunked.vm, serial.vm)


def test_robust_stability_in_processes_equals_serial(pool, cv_232, arm):
    fam = sp.monte_carlo(arm, rel=0.4, n=60, seed=2)
    w = np.geomspace(0.1, 500.0, 200)
    serial = sp.robust_stability(cv_232, arm, fam, omega=w)
    parallel = sp.robust_stability(cv_232, arm, fam, omega=w, executor=pool, chunks=7)
    np.testing.assert_array_equal(parallel.stable, serial.stable)
    np.testing.assert_array_equal(parallel.peak, serial.peak)
    np.testing.assert_array_equal(parallel.delta, serial.delta)
    with ThreadPoolExecutor(2) as threads:
        threaded = sp.robust_stability(cv_232, arm, fam, omega=w, executor=threads)
    np.testing.assert_array_equal(threaded.stable, serial.stable)


def test_dask_local_cluster_equals_serial(cv_233, arm):
    distributed = pytest.importorskip("dask.distributed")
    serial = sp.vector_margin_map(cv_233, arm, K=K, Td=TD)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        result = sp.vector_margin_map(cv_233, arm, K=K, Td=TD, executor=client.get_executor(),
                                      chunks=4)
        fam = sp.one_at_a_time(arm)
        rs = sp.robust_stability(cv_233, arm, fam, executor=client.get_executor())
    np.testing.assert_array_equal(result.vm, serial.vm)
    np.testing.assert_array_equal(result.stable, serial.stable)
    np.testing.assert_array_equal(rs.stable, sp.robust_stability(cv_233, arm, fam).stable)


def test_core_does_not_import_dask():
    code = "import sys, smithpred; print('dask' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_chunking_helpers():
    assert chunk_slices(10, None) == [slice(0, 10)]
    assert [s.stop - s.start for s in chunk_slices(10, None, chunks=3)] == [3, 4, 3]
    assert len(chunk_slices(3, None, chunks=8)) == 3
    assert run_chunks(abs, [-1, 2, -3]) == [1, 2, 3]
    with pytest.raises(sp.errors.InvalidParameterError):
        run_chunks(abs, [1], executor=object())
    with pytest.raises(sp.errors.InvalidParameterError):
        chunk_slices(4, None, chunks=0)
