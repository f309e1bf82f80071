"""The criterion's ESD against numpy's FFT: E(f) = |dt·rfft(x, n)|²."""

from __future__ import annotations

import numpy as np
import pytest

import vdamp


@pytest.mark.parametrize("n", [2, 8, 64, 512, 4096])
@pytest.mark.parametrize("length", [1, 137, 512, 1000])
def test_esd_equals_numpy_rfft(n: int, length: int) -> None:
    x = np.random.default_rng(length * 31 + n).normal(size=length)
    dt = 0.01
    expected = np.abs(dt * np.fft.rfft(x, n)) ** 2
    got = vdamp.esd(x, dt, n)
    assert got.shape == (n // 2 + 1,)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-15)


def test_esd_takes_lists_and_other_dtypes() -> None:
    np.testing.assert_allclose(vdamp.esd([1, 2, 3], 0.5, 4), np.abs(0.5 * np.fft.rfft([1.0, 2.0, 3.0], 4)) ** 2)


@pytest.mark.parametrize("n", [0, 1, 3, 500])
def test_esd_refuses_lengths_that_are_no_power_of_two(n: int) -> None:
    with pytest.raises(vdamp.ParameterError) as e:
        vdamp.esd(np.ones(8), 0.01, n)
    assert e.value.name == "n"


def test_esd_refuses_bad_intervals_and_arrays() -> None:
    with pytest.raises(vdamp.ParameterError):
        vdamp.esd(np.ones(8), 0.0, 8)
    with pytest.raises(vdamp.ParameterError):
        vdamp.esd(np.ones((2, 4)), 0.01, 8)
    with pytest.raises(vdamp.ParameterError):
        vdamp.esd(["a", "b"], 0.01, 8)


def test_check_spectra_are_the_esds_of_the_four_ranges() -> None:
    result = vdamp.check("fixtures/logs/rear_degraded.csv")
    assert result.t is not None and result.pitch_rate is not None and result.spectra is not None
    assert result.instants is not None and result.frequencies is not None
    t0, dt = result.t[0], 0.01
    assert result.spectra.shape == (4, 257)
    np.testing.assert_allclose(result.frequencies, np.fft.rfftfreq(512, dt), rtol=1e-12)
    for spectrum, (start, end) in zip(result.spectra, result.instants.ranges):
        i0 = int(max((start - t0) / dt + 0.5, 0.0))
        i1 = min(int(max((end - t0) / dt + 0.5, 0.0)), len(result.pitch_rate))
        expected = np.abs(dt * np.fft.rfft(result.pitch_rate[i0:i1], 512)) ** 2
        np.testing.assert_allclose(spectrum, expected, rtol=1e-9, atol=1e-18)
    # The criterion's maxima are the spectra's maxima up to 5 Hz.
    band = result.frequencies <= 5.0 + 1e-9
    assert result.front is not None and result.rear is not None
    assert result.front.excitation_esd_max == pytest.approx(result.spectra[0][band].max(), rel=1e-12)
    assert result.rear.oscillation_esd_max == pytest.approx(result.spectra[3][band].max(), rel=1e-12)
