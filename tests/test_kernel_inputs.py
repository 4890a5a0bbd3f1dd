"""The kernel's named inputs: parameter layouts, stop codes, the measurement model, the cache."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from auvsmc import Scenario, controller, paper_scenario, simulate
from auvsmc.control import laws
from auvsmc.control.controllers import CONTROLLERS
from auvsmc.model.parts import ChannelNoise, InitialState, Noise
from auvsmc.sim import kernel


def test_each_layout_is_a_permutation_of_its_positions() -> None:
    for law, layout in laws.PARAMETER_LAYOUT.items():
        assert sorted(layout.values()) == list(range(len(layout))), law
        assert len(layout) <= laws.N_PARAMS


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_every_controller_packs_its_law_layout(name: str) -> None:
    ctrl = controller(name)
    assert ctrl.law_id is not None
    assert ctrl.law_parameters().shape == (len(laws.PARAMETER_LAYOUT[ctrl.law_id]),)


def test_named_positions_hold_the_named_fields() -> None:
    p = controller("asmc", eps=0.07, sigma=0.3, dead_zone=0.01, k_max=9.0).law_parameters()
    assert p[laws.ASMC_EPS] == 0.07 and p[laws.ASMC_SIGMA] == 0.3
    assert p[laws.ASMC_DEAD_ZONE] == 0.01 and p[laws.ASMC_K_MAX] == 9.0
    p = controller("bartoszewicz-1", k1=(2.0, 3.0), s0=(0.4, 0.5)).law_parameters()
    assert (p[laws.BART_K1_1], p[laws.BART_K1_2]) == (2.0, 3.0)
    assert (p[laws.BART_S0_1], p[laws.BART_S0_2]) == (0.4, 0.5)


def test_pack_parameters_refuses_a_missing_or_unknown_name() -> None:
    with pytest.raises(ValueError, match=r"missing \['phi'\]"):
        laws.pack_parameters(laws.LAW_BLC, k_1=1.0, k_2=1.0)
    with pytest.raises(ValueError, match=r"unknown \['kappa'\]"):
        laws.pack_parameters(laws.LAW_BLC, k_1=1.0, k_2=1.0, phi=0.1, kappa=2.0)


def test_measure_adds_the_noise_of_v_r_psi_y() -> None:
    x = (1.0, 2.0, 3.0, 4.0, 5.0)
    noise = (0.1, 0.2, 0.3, 0.4, 0.5)
    assert kernel.measure(x, noise) == (1.1, 2.2, 3.3, 5.5)


def test_the_two_singular_checks_have_their_own_codes() -> None:
    # |cos psi_m| < tol at the first sample: psi0 = pi/2 - 1e-4, tol 1e-3.
    start = InitialState(psi=math.pi / 2 - 1e-4)
    sc = paper_scenario(noise=False, duration=0.01, initial_state=start)
    res = simulate(sc, controller("blc"), seed=0)
    assert res.status == "singular" and "|cos psi_m| = 0.0001 < 0.001" in res.message
    # A jump of psi_m across pi/2 between two samples, with |cos| above tol at both: a huge
    # noise sample on psi only changes the sign of cos psi_m.
    noise = Noise(psi=ChannelNoise(std=10.0), y=None)
    sc = Scenario(duration=0.01, noise=noise, singular_tol=1e-9)
    res = simulate(sc, controller("blc"), seed=3)
    assert res.status == "singular" and "changed sign" in res.message
    psi_m = res["psi_m"]
    assert np.sign(np.cos(psi_m[-1])) != np.sign(np.cos(psi_m[-2]))


def test_status_codes_are_distinct_and_public_names_kept() -> None:
    codes = (
        kernel.STATUS_OK,
        kernel.STATUS_SINGULAR_COS,
        kernel.STATUS_SINGULAR_SIGN,
        kernel.STATUS_DIVERGED,
    )
    assert len(set(codes)) == 4
    assert set(kernel.STATUS_CODES.values()) == {"ok", "singular", "diverged"}


def test_a_second_process_loads_the_compiled_loop_from_the_cache(tmp_path) -> None:
    # A fresh interpreter compiles the loop into an empty cache directory of its own (no other
    # test process writes there: the suite's workers share theirs), and a second one must then
    # load it (a cache hit) instead of compiling it again.
    script = textwrap.dedent(
        """
        from auvsmc import Scenario, controller, paper_scenario, simulate
        from auvsmc.sim.kernel import closed_loop
        simulate(paper_scenario(duration=0.01), controller("asmc"), seed=0)
        stats = closed_loop.stats
        print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))
        """
    )
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}

    def run() -> list[str]:
        return subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, check=True, env=env
        ).stdout.split()

    assert run() == ["0", "1"]  # compiled and written
    assert run() == ["1", "0"]  # loaded
