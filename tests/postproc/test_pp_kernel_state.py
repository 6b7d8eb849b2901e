"""The kernel-state model (tadd_post.kernel_state) on synthetic windows with a known answer:
a constant-rate kernel through the hull rule against the closed form, the shrinking against
its exponential, an Ornstein-Uhlenbeck rate's variance, persistence and relaxation time
recovered by the estimator, the Monte Carlo's mean and spread against the analytic ones, and
bad input named. No LIGGGHTS."""

import numpy as np
import pandas as pd
import pytest

from pp_helpers import write_synthetic_grain_run
from pp_paths import RUN_SMALL
from tadd_post import cli
from tadd_post.kernel_state import (GrainState, KernelStateError, estimate, simulate,
                                    simulate_cup)

SCALE, ENDO, HULL = 5.0, 0.2, 0.08
PARAMS = {"wear_scale": SCALE, "endosperm": ENDO}


def state_of(mu, D_end, window_s=10.0, P=0.0, K=0.0, beta=3.0, form="white", a=0.0, tau=1.0,
             v=0.0):
    """A fitted state by hand: one cup of kernels of equal size at demand D_end."""
    D_end = np.atleast_1d(np.asarray(D_end, float))
    n = len(D_end)
    kernels = pd.DataFrame({"run": "r", "cup": 1, "id": np.arange(1, n + 1), "m0": 1e-5,
                            "r0": 1e-3, "lr0": 0.0, "D_end": D_end, "xbar": 0.0})
    cups = pd.DataFrame([{"run": "r", "cup": 1, "grain": "g", "n_kernels": n,
                          "window_s": window_s, "mean_rate": mu, "mean_demand_end": D_end.mean()}])
    return GrainState(grain="g", window_s=window_s, bin_s=0.1, n_kernels=n, n_cups=1, v=v,
                      c=0.0, a=a, tau=tau, persistent_var=P, diffusion=K, size_var=0.0,
                      size_exponent=beta, size_exponent_se=0.0, skewness=0.0, form=form,
                      acf=pd.DataFrame(), cups=cups, kernels=kernels)


def closed_form(D):
    """The hull rule worked out by hand: the coat at the asked rate, then the endosperm."""
    x = SCALE * D
    return x if x <= HULL else HULL + ENDO * (x - HULL)


def test_constant_rate_kernel_through_the_hull_rule():
    mu, D0, T = 2e-4, 1e-3, 10.0
    st = state_of(mu, [D0], window_s=T)
    times = [10.0, 40.0, 70.0, 100.0, 200.0]
    sim = simulate_cup(st, st.kernels, mu, times, PARAMS, HULL, clones=1, shrink=False, rng=1)
    for k, t in enumerate(times):
        D = D0 + mu * (t - T)
        assert sim["demand"][k, 0] == pytest.approx(D, rel=1e-12)
        assert sim["removed"][k, 0] == pytest.approx(closed_form(D), rel=1e-12)
        assert sim["hull_left"][k, 0] == pytest.approx(max(HULL - SCALE * D, 0.0), abs=1e-15)
    # the coat is through at T + (HULL / SCALE - D0) / mu = 80 s: dehulled at 100 s, not 70 s
    from tadd_post.kernel_state import cup_summary
    s = cup_summary(sim, HULL).set_index("t_s")
    assert s.loc[70.0, "pct_dehulled"] == 0.0 and s.loc[100.0, "pct_dehulled"] == 100.0


def test_shrinking_follows_its_exponential():
    # beta = 3, bed held: dD/dt = mu (1 - f) / (1 - f_T); in the coat f = s D, so
    # 1 - f(t) = (1 - f_T) exp(-s mu (t - T) / (1 - f_T))
    mu, D0, T = 2e-4, 2e-3, 5.0
    st = state_of(mu, [D0], window_s=T, beta=3.0)
    t = 60.0
    sim = simulate_cup(st, st.kernels, mu, [t], PARAMS, HULL, clones=1, bed=False, dt=0.01,
                       rng=1)
    fT = SCALE * D0
    want = 1.0 - (1.0 - fT) * np.exp(-SCALE * mu * (t - T) / (1.0 - fT))
    assert want < HULL
    assert sim["removed"][0, 0] == pytest.approx(want, rel=2e-4)
    # and the rate without shrinking is larger: the linear answer
    lin = simulate_cup(st, st.kernels, mu, [t], PARAMS, HULL, clones=1, shrink=False, rng=1)
    assert lin["removed"][0, 0] == pytest.approx(SCALE * (D0 + mu * (t - T)), rel=1e-12)
    assert lin["removed"][0, 0] > sim["removed"][0, 0]


def test_monte_carlo_mean_and_spread_against_the_analytic_ones():
    mu, D0, T, K = 1e-4, 5e-4, 10.0, 0.05
    st = state_of(mu, np.full(200, D0), window_s=T, K=K)
    t = 100.0
    res = simulate(st, [t], PARAMS, HULL, clones=50, seed=3, shrink=False)
    # before the coat is through the cup's % removed is s times its mean demand
    D_mean = D0 + mu * (t - T)
    assert SCALE * D_mean < HULL
    n = 200 * 50
    sd_D = mu * np.sqrt(2.0 * K * (t - T))
    got = res["mean"]["pct_removed"].iloc[0]
    assert got == pytest.approx(100.0 * SCALE * D_mean, abs=4 * 100 * SCALE * sd_D / np.sqrt(n))
    sim = simulate_cup(st, st.kernels, mu, [t], PARAMS, HULL, clones=50, shrink=False, rng=4)
    assert np.std(sim["demand"][0]) == pytest.approx(sd_D, rel=0.05)


def synthetic_window(n=400, mu=1e-4, sigma2=0.09, tau=1.0, P=0.01, T=30.0, dt=0.1, seed=0):
    """Kernels whose rate is mu (1 + b + y): b persistent (variance P), y an OU part (variance
    sigma2, relaxation tau), sampled every dt; the demand their exact integral."""
    rng = np.random.default_rng(seed)
    nt = int(round(T / dt))
    b = rng.normal(0.0, np.sqrt(P), n)
    y = rng.normal(0.0, np.sqrt(sigma2), n)
    dec = np.exp(-dt / tau)
    D = np.zeros((n, nt + 1))
    for k in range(nt):
        D[:, k + 1] = D[:, k] + mu * (1.0 + b + y) * dt
        y = y * dec + np.sqrt(sigma2 * (1 - dec ** 2)) * rng.standard_normal(n)
    t = np.round(np.arange(nt + 1) * dt, 9)
    rows = pd.DataFrame({"run": "synthetic", "cup": np.repeat(np.arange(n) % 2 + 1, nt + 1),
                         "grain": "g", "id": np.repeat(np.arange(1, n + 1), nt + 1),
                         "t_s": np.tile(t, n), "m0": 1e-5,
                         "r0": np.repeat(1e-3 * np.exp(rng.normal(0, 0.05, n)), nt + 1),
                         "demand": D.ravel()})
    return rows


def test_ou_rate_recovered_by_the_estimator():
    sigma2, tau, P = 0.09, 1.0, 0.01
    st = estimate(synthetic_window(sigma2=sigma2, tau=tau, P=P), "g", bin_s=0.1,
                  max_lag_frac=0.3)
    # stationary variance of the relative rate, and its shares
    assert st.v == pytest.approx(sigma2 + P, rel=0.1)
    assert st.a * st.v == pytest.approx(sigma2, rel=0.15)
    assert st.c * st.v == pytest.approx(P, rel=0.3)
    assert st.tau == pytest.approx(tau, rel=0.2)
    assert st.form == "ou"
    # the measured ACF is the OU's exp(-lag/tau) above the persistent plateau
    lag = st.acf["lag_s"].to_numpy()
    want = (P + sigma2 * np.exp(-lag / tau)) / (P + sigma2)
    assert np.max(np.abs(st.acf["acf"].to_numpy()[lag <= 3] - want[lag <= 3])) < 0.05
    # a rate blind to size: beta = 3 (demand rate ~ R0^0)
    assert st.size_exponent == pytest.approx(3.0, abs=4 * st.size_exponent_se + 0.05)


def sized_window(b, c, n=600, mu=1e-4, T=10.0, dt=0.1, seed=5):
    """Kernels whose rate is mu exp(b lr + c lr^2) / mean, lr their log radius about the mean,
    and nothing else: the demand their exact integral."""
    rng = np.random.default_rng(seed)
    r0 = 1e-3 * np.exp(rng.normal(0.0, 0.08, n))
    lr = np.log(r0) - np.log(r0).mean()
    p = np.exp(b * lr + c * lr ** 2)
    p /= p.mean()
    t = np.round(np.arange(int(round(T / dt)) + 1) * dt, 9)
    D = mu * p[:, None] * t[None, :]
    return pd.DataFrame({"run": "sized", "cup": 1, "grain": "g",
                         "id": np.repeat(np.arange(1, n + 1), len(t)), "t_s": np.tile(t, n),
                         "m0": 1e-5, "r0": np.repeat(r0, len(t)), "demand": D.ravel()}), lr, p


def test_curved_size_term_recovered_and_carried():
    b, c = -1.3, 1.7
    win, lr, p = sized_window(b, c)
    curved = estimate(win, "g", size_form="curved")
    power = estimate(win, "g", size_form="power")
    assert curved.size_form == "curved" and power.size_form == "power"
    # the parabola in log-log is recovered exactly (no noise); the power law has none
    assert curved.size_b == pytest.approx(b, abs=1e-6)
    assert curved.size_c == pytest.approx(c, abs=1e-5)
    assert power.size_c == 0.0 and power.size_b == pytest.approx(power.size_exponent - 3.0)
    # the size factor is the kernels' own relative rate, the power law's is not at the ends
    f = curved.size_factor(lr)
    assert f / f.mean() == pytest.approx(p, rel=1e-9)
    g = power.size_factor(lr)
    big = lr > np.quantile(lr, 0.95)
    assert np.all((g / g.mean())[big] < p[big])
    # carried on without shrinking, each kernel keeps its own rate: D(t) = mu p t
    mu = float(curved.cups["mean_rate"].iloc[0])
    sim = simulate_cup(curved, curved.kernels, mu, [10.0, 50.0], PARAMS, HULL, clones=1,
                       shrink=False, rng=1)
    order = np.argsort(curved.kernels["id"].to_numpy())
    assert sim["demand"][1][order] == pytest.approx(mu * p * 50.0, rel=1e-6)


def test_bad_size_form_is_named():
    win, _, _ = sized_window(-1.0, 0.0, n=50)
    with pytest.raises(KernelStateError, match="size form 'cubic'"):
        estimate(win, "g", size_form="cubic")


def test_white_rates_give_the_white_form_and_their_diffusion():
    # tau far below the bin: the rate forgets within a bin; the spread grows as 2 K t with
    # K = sigma2 tau_eff; the persistent part alone stays
    st = estimate(synthetic_window(sigma2=0.5, tau=0.02, P=0.004, seed=2), "g", bin_s=0.1)
    assert st.form == "white"
    assert st.persistent_var == pytest.approx(0.004, rel=0.3)
    # integrated OU sampled at dt: its relative demand spreads as 2 K t, K = sigma2 dt/2
    # (1 + dec)/(1 - dec) with dec = exp(-dt/tau) for a rate held over each dt
    dec = np.exp(-0.1 / 0.02)
    assert st.diffusion == pytest.approx(0.5 * 0.1 / 2 * (1 + dec) / (1 - dec), rel=0.15)


def test_bad_input_is_named():
    w = synthetic_window(n=20, T=2.0)
    with pytest.raises(KernelStateError, match="'rice'"):
        estimate(w, "rice")
    with pytest.raises(KernelStateError, match="form 'gauss'"):
        estimate(w, "g", form="gauss")
    with pytest.raises(KernelStateError, match="rate bin 0.15"):
        estimate(w, "g", bin_s=0.15)
    uneven = w[~np.isclose(w["t_s"], 0.5)]
    with pytest.raises(KernelStateError, match="not evenly spaced"):
        estimate(uneven, "g")
    st = state_of(1e-4, [1e-3], window_s=10.0)
    with pytest.raises(KernelStateError, match="window's end 10"):
        simulate(st, [5.0], PARAMS, HULL)
    with pytest.raises(KernelStateError, match="clones 0"):
        simulate(st, [20.0], PARAMS, HULL, clones=0)
    with pytest.raises(KernelStateError, match="endosperm"):
        simulate(st, [20.0], {"wear_scale": 5.0}, HULL)
    # a run folder whose dumps lack the fix's demand column
    from tadd_post.kernel_state import window_demand
    with pytest.raises(KernelStateError, match=r"f_wear\[5\]"):
        window_demand(RUN_SMALL)


def test_a_run_folder_through_the_command(tmp_path, capsys):
    # one cup of 8 equal kernels, each at its own constant rate over a 5 s window: the model
    # keeps each kernel's rate (nothing else varies) and shrinks the cup's load as 1 - fbar
    # (equal sizes: beta 0, the bed's exponent 1); before the coat is through fbar = s Dbar,
    # so 1 - s Dbar(t) = (1 - s Dbar(T)) exp(-s mu (t - T) / (1 - s Dbar(T)))
    rates = 1e-4 * (1.0 + 0.05 * np.arange(8))
    run = write_synthetic_grain_run(tmp_path / "win", {1: "sorghum"},
                                    lambda k, i, t: rates[i] * t, {1: [2e-5] * 8}, scale=2.0,
                                    hull={1: 0.08}, endosperm=0.1, t_end=5.0, dump_dt=0.1)
    out = tmp_path / "ks.csv"
    assert cli.main(["kernel-state", str(run), "--to", "60", "--every", "30", "--bootstrap",
                     "0", "--csv", str(out), "--hull-left", str(tmp_path / "hull.csv")]) == 0
    hull = pd.read_csv(tmp_path / "hull.csv")
    assert len(hull) == 8 * 16 and (hull["hull_left_pct"] > 0).all()   # all still in the coat
    got = pd.read_csv(out).set_index("t_s")
    s, mu, T = 2.0, rates.mean(), 5.0
    xT = s * mu * T
    want = 100.0 * (1.0 - (1.0 - xT) * np.exp(-s * mu * (60.0 - T) / (1.0 - xT)))
    assert want / 100.0 < 0.08           # still in the coat
    assert got.loc[60.0, "pct_removed"] == pytest.approx(want, rel=1e-3)
    assert got.loc[5.0, "pct_removed"] == pytest.approx(100.0 * xT, rel=1e-6)
    assert cli.main(["kernel-state", str(run), "--to", "4"]) == 1
    assert "--to 4: not past the window's end, 5 s" in capsys.readouterr().err
    # the size term's form is the command's to choose, and is reported with the parameters
    for form in ("power", "curved"):
        assert cli.main(["kernel-state", str(run), "--to", "60", "--parameters",
                         "--size-form", form]) == 0
        assert form in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["kernel-state", str(run), "--to", "60", "--size-form", "cubic"])
    assert "--size-form: invalid choice: 'cubic'" in capsys.readouterr().err
