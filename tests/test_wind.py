"""Wind: Dryden spectra and intensities, gusts, windows, drag, determinism, schemas (docs/disturbances.md#wind)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from pydantic import ValidationError
from scipy.signal import welch

from aeroarm.conventions import rot_z, rpy_to_matrix
from aeroarm.errors import InputError
from aeroarm.robot import Airframe, Rotor, load_robot
from aeroarm.robot.description import Drag
from aeroarm.robot.loader import robot_path
from aeroarm.seeding import rng
from aeroarm.world.air import drag_force
from aeroarm.world.wind import Gust, Turbulence, Wind, WindField

KNOT = 1852.0 / 3600.0
AIRSPEED = 50.0
ALTITUDE = 30.48  # 100 ft
TURBULENCE = Turbulence(intensity="moderate", altitude_m=ALTITUDE, airspeed_m_s=AIRSPEED)


def analytic_psd_hz(f: np.ndarray, sigma: float, length: float, order: int) -> np.ndarray:
    """MIL-F-8785C one-sided Dryden PSD in Hz, S(f) = 2π Φ(2πf), Φ(ω) the temporal one-sided PSD."""
    x = (length / AIRSPEED * 2.0 * np.pi * f) ** 2
    if order == 1:
        phi = sigma**2 * 2.0 * length / (np.pi * AIRSPEED) / (1.0 + x)
    else:
        phi = sigma**2 * length / (np.pi * AIRSPEED) * (1.0 + 3.0 * x) / (1.0 + x) ** 2
    return 2.0 * np.pi * phi


def folded(f: np.ndarray, fs: float, sigma: float, length: float, order: int) -> np.ndarray:
    """The analytic PSD of the process sampled at ``fs``: Σ_k S(|f + k fs|) (aliasing folds it back)."""
    shifts = np.arange(-400, 401)[:, None] * fs
    return analytic_psd_hz(np.abs(f[None, :] + shifts), sigma, length, order).sum(axis=0)


def turbulence_series(dt: float, duration_s: float, seed: int) -> np.ndarray:
    """Turbulence alone (zero mean wind: u, v, w are world x, y, z)."""
    return WindField(Wind(turbulence=TURBULENCE), rng(seed, "wind", 0), dt, duration_s, 10.0).series


@pytest.mark.slow
def test_dryden_psd_matches_the_analytic_one() -> None:
    """Welch PSD (Hann, 1024-sample segments, one-sided, units²/Hz) of 1e5 s of turbulence sampled at 5 Hz
    against the analytic MIL-F-8785C PSD folded at the sampling rate (the exact sampled series carries all of
    σ², so the part above Nyquist reappears below it: +2.7 % for w at low frequency), over 0.02–0.5 Hz (above
    the lowest resolved bins, spacing 0.005 Hz, and a tenth of the sampling rate; the corners are at 0.05 Hz
    for u, v and 0.26 Hz for w).

    Tolerances: the mean log-ratio over the band |·| < 0.03 (~6 standard errors: ~975 segments give a bin a
    relative scatter of ~3.5 %, ~50 independent bins average it down) and each average of 8 adjacent bins
    within 10 % (~5 standard errors). Measured (seed 1), u, v, w: mean log-ratio −0.010, 0.006, 0.000;
    worst 8-bin average 2.6 %, 3.5 %, 2.7 % (worst single bin 10 %).
    """
    dt = 0.2
    series = turbulence_series(dt, 1e5, seed=1)
    freq, psd = welch(series, fs=1.0 / dt, nperseg=1024, axis=0)
    band = (freq >= 0.02) & (freq <= 0.5)
    sigma, length = TURBULENCE.scales(ALTITUDE)
    for axis, order in enumerate((1, 2, 2)):
        ratio = psd[band, axis] / folded(freq[band], 1.0 / dt, sigma[axis], length[axis], order)
        assert abs(np.mean(np.log(ratio))) < 0.03, axis
        groups = ratio[: ratio.size // 8 * 8].reshape(-1, 8).mean(axis=1)
        assert np.max(np.abs(groups - 1.0)) < 0.10, axis


@pytest.mark.parametrize(("dt", "duration_s"), [(0.2, 1e5), (2.0, 2e5), (20.0, 2e6)])
@pytest.mark.slow
def test_dryden_variance_at_any_step(dt: float, duration_s: float) -> None:
    """The mean square of each component is σ² within 4 %, also at steps (2 s, 20 s) longer than T_w =
    L_w/V = 0.61 s and T_u = 3.1 s: the discretisation is exact. 4 % is ≥ 5 standard errors, (2 T_u/D)^½ ≈
    0.8 % at most."""
    series = turbulence_series(dt, duration_s, seed=2)
    sigma, _ = TURBULENCE.scales(ALTITUDE)
    np.testing.assert_allclose(np.mean(series**2, axis=0), sigma**2, rtol=0.04)


@pytest.mark.slow
def test_dryden_is_stationary_from_the_first_sample() -> None:
    """The first sample over 300 seeds has mean square σ² within 30 % (3.7 standard errors, (2/300)^½ = 8 %):
    the filters start from their stationary distribution, not from rest."""
    first = np.array([turbulence_series(1e-3, 0.0, seed)[0] for seed in range(300)])
    sigma, _ = TURBULENCE.scales(ALTITUDE)
    np.testing.assert_allclose(np.mean(first**2, axis=0), sigma**2, rtol=0.3)


def test_low_altitude_scales_by_hand() -> None:
    """h = 100 ft, light: W20 = 15 kn, σ_w = 1.5 kn = 0.77167 m/s, 0.177 + 0.000823 h = 0.2593,
    σ_u = σ_v = σ_w / 0.2593^0.4 = 1.3241 m/s, L_u = L_v = 100 / 0.2593^1.2 = 505.17 ft = 153.98 m,
    L_w = 100 ft = 30.48 m. At and above 1000 ft (clamped): 0.177 + 0.823 = 1, so σ_u = σ_w, L_u = L_w = 1000 ft;
    below 10 ft: L_w = 10 ft."""
    sigma, length = Turbulence(intensity="light").scales(30.48)
    np.testing.assert_allclose(sigma, [1.3241, 1.3241, 0.77167], rtol=1e-4)
    np.testing.assert_allclose(length, [153.98, 153.98, 30.48], rtol=1e-4)
    sigma, length = Turbulence(intensity="severe").scales(2000.0)
    np.testing.assert_allclose(sigma, np.full(3, 4.5 * KNOT), rtol=1e-12)
    np.testing.assert_allclose(length, np.full(3, 304.8), rtol=1e-12)
    assert Turbulence().scales(0.5)[1][2] == pytest.approx(3.048)
    sigma, _ = Turbulence(sigma=(1.0, 2.0, 3.0)).scales(30.48)
    np.testing.assert_array_equal(sigma, [1.0, 2.0, 3.0])


def test_turbulence_axes_follow_the_mean_wind() -> None:
    """With only σ_u, a mean wind along world y puts all the turbulence on world y."""
    wind = Wind(mean=(0.0, 5.0, 0.0), turbulence=Turbulence(sigma=(2.0, 0.0, 0.0), altitude_m=30.0))
    series = WindField(wind, rng(0, "wind", 0), 0.01, 100.0, 1.0).series
    np.testing.assert_array_equal(series[:, [0, 2]], 0.0)
    assert np.std(series[:, 1]) > 0.5


def test_gust_peak_and_quarter_point() -> None:
    """1 − cos gust, onset 1 s, 2 s long, amplitude (4, −2, 1): peak (the amplitude) at 2 s; at the quarter
    point 1.5 s, amplitude/2 (1 − cos(π/2)) = amplitude/2; zero before onset and from its end on."""
    wind = Wind(mean=(1.0, 0.0, 0.0), gusts=[Gust(t_start=1.0, duration_s=2.0, amplitude=(4.0, -2.0, 1.0))])
    field = WindField(wind, rng(0, "wind", 0), 0.01, 5.0, 1.0)
    np.testing.assert_allclose(field.velocity(2.0), [5.0, -2.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(field.velocity(1.5), [3.0, -1.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(field.velocity(0.99), [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(field.velocity(3.0), [1.0, 0.0, 0.0], atol=1e-12)


def test_window_switches_the_wind_off() -> None:
    wind = Wind(t_start=1.0, t_end=2.0, mean=(5.0, 0.0, 0.0), turbulence=Turbulence(altitude_m=10.0))
    field = WindField(wind, rng(0, "wind", 0), 1e-3, 3.0, 1.0)
    for t in (0.0, 0.999, 2.0, 2.5, 3.0, 10.0):
        np.testing.assert_array_equal(field.velocity(t), 0.0)
    assert np.all(np.linalg.norm(field.series[1000:2000], axis=1) > 0.0)
    assert field.velocity(1.0)[0] != 0.0


def test_drag_on_a_hovering_base() -> None:
    """5 m/s mean wind on a level hovering base, default CdA_x = 0.04 m²: ½ ρ CdA v² = ½ 1.225 0.04 25 =
    0.6125 N downwind."""
    field = WindField(Wind(mean=(5.0, 0.0, 0.0)), rng(0, "wind", 0), 1e-3, 1.0, 1.0)
    drag = Drag()
    force = drag_force(field.velocity(0.5), np.zeros(3), np.eye(3), drag.base_area_coefficients, drag.air_density)
    np.testing.assert_allclose(force, [0.6125, 0.0, 0.0], atol=1e-12)


def test_drag_on_a_rotated_moving_body() -> None:
    """Yaw 90°: a wind along world x meets the base's −y face, so CdA_y acts: ½ 1.225 0.06 25 = 0.91875 N;
    rolled 90° too, CdA_z: ½ 1.225 0.08 25 = 1.225 N.
    A body sinking at 2 m/s in still air feels ½ 1.225 0.08 4 = 0.196 N upwards. A scalar CdA (a link):
    |v_r| = 5 m/s, F = ½ 1.225 0.007 5 v_r = 0.0214375 v_r whatever the rotation."""
    areas = np.array([0.04, 0.06, 0.08])
    force = drag_force([5.0, 0.0, 0.0], np.zeros(3), rot_z(np.pi / 2.0), areas, 1.225)
    np.testing.assert_allclose(force, [0.91875, 0.0, 0.0], atol=1e-12)
    rolled = rpy_to_matrix([np.pi / 2.0, 0.0, np.pi / 2.0])  # base x, y, z along world y, z, x: CdA_z acts
    force = drag_force([5.0, 0.0, 0.0], np.zeros(3), rolled, areas, 1.225)
    np.testing.assert_allclose(force, [1.225, 0.0, 0.0], atol=1e-12)
    force = drag_force(np.zeros(3), [0.0, 0.0, -2.0], rot_z(0.3), areas, 1.225)
    np.testing.assert_allclose(force, [0.0, 0.0, 0.196], atol=1e-12)
    force = drag_force([1.0, 3.0, 0.0], [-2.0, -1.0, 0.0], rot_z(0.8), 0.007, 1.225)
    np.testing.assert_allclose(force, 0.0214375 * np.array([3.0, 4.0, 0.0]), atol=1e-12)


def test_same_seed_same_series_other_entry_other_series() -> None:
    """Bit-identical for the same stream; another entry's stream differs; a longer run extends the series."""
    wind = Wind(mean=(3.0, 1.0, 0.0), turbulence=Turbulence(intensity="severe", altitude_m=20.0))
    first = WindField(wind, rng(7, "wind", 0), 1e-3, 20.0, 1.0).series
    again = WindField(wind, rng(7, "wind", 0), 1e-3, 20.0, 1.0).series
    other = WindField(wind, rng(7, "wind", 1), 1e-3, 20.0, 1.0).series
    longer = WindField(wind, rng(7, "wind", 0), 1e-3, 30.0, 1.0).series
    assert np.array_equal(first, again)
    assert not np.allclose(first, other)
    np.testing.assert_allclose(longer[: first.shape[0]], first, rtol=0.0, atol=1e-12)


def test_gust_outside_the_window_is_rejected() -> None:
    with pytest.raises(ValidationError) as error:
        Wind(t_start=0.0, t_end=5.0, gusts=[{"t_start": 4.0, "duration_s": 2.0, "amplitude": (1.0, 0.0, 0.0)}])
    assert error.value.errors()[0]["loc"] == ("gusts",)
    assert "gust 0 spans [4.0, 6.0] s, outside the window [0.0, 5.0) s" in str(error.value)
    with pytest.raises(ValidationError, match="gust 0"):
        Wind(t_start=3.0, gusts=[{"t_start": 2.0, "duration_s": 2.0, "amplitude": (1.0, 0.0, 0.0)}])


def test_negative_gust_duration_is_rejected() -> None:
    with pytest.raises(ValidationError) as error:
        Wind(gusts=[{"t_start": 1.0, "duration_s": -1.0, "amplitude": (1.0, 0.0, 0.0)}])
    assert error.value.errors()[0]["loc"] == ("gusts", 0, "duration_s")


def test_airframe_drag_defaults(robot) -> None:
    drag = robot.airframe.drag
    assert drag.air_density == 1.225
    np.testing.assert_array_equal(drag.base_area_coefficients, [0.04, 0.04, 0.08])
    assert drag.link_area_coefficients == {}
    rotor = Rotor(np.zeros(3), 1)
    built = Airframe((rotor,) * 4, 0.0, 15.0, 0.016, None, np.zeros(5), np.zeros(5)).drag
    assert built.air_density == drag.air_density and built.link_area_coefficients == {}
    np.testing.assert_array_equal(built.base_area_coefficients, drag.base_area_coefficients)


def airframe_with_drag(tmp_path: Path, drag: dict) -> Path:
    source = robot_path(None)
    raw = yaml.safe_load(source.read_text(encoding="utf-8"))
    raw["urdf"] = str((source.parent / raw["urdf"]).resolve())
    raw["drag"] = drag
    path = tmp_path / "airframe.yaml"
    path.write_text(yaml.safe_dump(raw), encoding="utf-8")
    return path


def test_airframe_link_drag_loads_and_unknown_links_are_named(tmp_path: Path) -> None:
    path = airframe_with_drag(tmp_path, {"link_area_coefficients": {"link2": 0.007}, "air_density": 1.0})
    drag = load_robot(path).airframe.drag
    assert drag.link_area_coefficients == {"link2": 0.007} and drag.air_density == 1.0
    np.testing.assert_array_equal(drag.base_area_coefficients, [0.04, 0.04, 0.08])
    path = airframe_with_drag(tmp_path, {"link_area_coefficients": {"link9": 0.007}})
    with pytest.raises(InputError, match=r"airframe.yaml: drag.link_area_coefficients: unknown arm link\(s\) "
                                         r"\['link9'\]; arm links are \['link1'"):
        load_robot(path)
    path = airframe_with_drag(tmp_path, {"base_area_coefficients": [0.04, -0.04, 0.08]})
    with pytest.raises(InputError, match="drag.base_area_coefficients: drag areas must be non-negative"):
        load_robot(path)
