"""The D435i's IMU (Bosch BMI055): a finely sampled true motion in, clean and noisy streams out.

Per sensor (accelerometer, gyroscope) and per axis of the sensor frame S, at the sensor's own
rate (the continuous-time Kalibr/EuRoC noise model, plus what the chip adds):

    clean = R @ truth, averaged over one sample period centred on the sample instant
    noisy = Q(clip(clean + b_on + b_rw(t) + n(t) + v(t)))

b_on: turn-on bias, drawn once per axis; b_rw: bias random walk, density K (a cumsum of
N(0, K^2 / rate) steps); n: white noise, density N (discrete std N * sqrt(rate)); v: optional
band-limited vibration (accelerometer only, a random-phase sum of sinusoids); clip: the selected range; Q: the ADC's two's-
complement code, step = 2 * range / 2**bits. ``bias`` = b_on + b_rw, the EuRoC ground truth's
b_w / b_a.

Frames: truth comes in the simulator's IMU site frame (MuJoCo: z up, so the accelerometer, which
gives specific force, reads +9.81 on z at rest). ``ImuModel.axes`` is the fixed rotation
sensor-from-site; the default ``Z_DOWN_AXES`` (180 deg about x) is the paper's convention, in
which Z reads about -9.8 at rest (Table III). The same rotation applies to both sensors.

Time: the chip samples on its own clock at t[0] + k / rate; each sample's timestamp carries
the jitter (a timestamping error, clipped to a quarter period so it never reorders samples),
not its value. Seeds: one SeedSequence in; per sensor and per process (white noise, turn-on
bias, random walk, jitter, vibration) a child derived from it without consuming it, and per
block of ImuSampler.BLOCK_S seconds of samples a child of that, so the same seed gives the
same streams, switching vibration on changes no other draw, and a stream is the same whole
or streamed in pieces (``ImuModel.sampler``), a longer run extending a shorter one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

STANDARD_GRAVITY = 9.80665
"""Standard gravity, m/s^2 (1 g)."""

ACCEL_RATES_HZ = (62.5, 250.0)
"""Accelerometer rates the D435i offers, Hz."""

GYRO_RATES_HZ = (200.0, 400.0)
"""Gyroscope rates the D435i offers, Hz."""

ACCEL_RANGES_G = (2.0, 4.0, 8.0, 16.0)
"""BMI055 accelerometer ranges, +- g."""

GYRO_RANGES_DPS = (125.0, 250.0, 500.0, 1000.0, 2000.0)
"""BMI055 gyroscope ranges, +- deg/s."""

Z_DOWN_AXES = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))
"""Sensor-from-site rotation of the paper's convention: x kept, y and z flipped (z down)."""

SITE_AXES = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
"""Identity: the sensor frame is the simulator's site frame (z up, +9.81 on z at rest)."""

EUROC_IMU_HEADER = (
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]"
)
"""Header of EuRoC's imu0/data.csv (docs/DESIGN.md, "File formats")."""

_ACCEL, _GYRO = 0, 1  # seed children of the root, per sensor
_WHITE, _TURN_ON, _WALK, _JITTER, _VIBRATION = range(5)  # seed children of a sensor
_JITTER_CLIP = 0.25  # jitter is clipped to this fraction of the sample period
_UNIFORM_RTOL = 1e-3  # allowed deviation of t's steps from their mean, relative


@dataclass(frozen=True)
class Vibration:
    """Band-limited accelerometer vibration (propulsion, mount): flat spectrum over a band.

    rms: RMS per selected axis over the stream, m/s^2, >= 0 (0 = off); scaled exactly.
    centre_hz: centre of the band, Hz, > 0.
    bandwidth_hz: width of the band, Hz, > 0, with centre_hz - bandwidth_hz / 2 >= 0; a band
        narrower than one FFT bin of the stream (1 / duration) gets its nearest bin.
    axes: sensor-frame axes it acts on (0 = x, 1 = y, 2 = z), distinct.

    Table III's "typical frequency" of 2-3 Hz on Z, which waves on this hull cannot produce
    (FINDINGS.md), fits Vibration(rms=0.055, centre_hz=2.5, bandwidth_hz=1.0): the sea row's
    Z std of 0.06 m/s^2 less the white noise (0.023 at 250 Hz) leaves about 0.055. It is
    a random-phase sum of 64 sinusoids over the band (bandnoise.py): its RMS over a long
    stream is ``rms`` (within a few percent over a minute), and a longer stream extends a
    shorter one rather than redrawing it.
    """

    rms: float
    centre_hz: float = 2.5
    bandwidth_hz: float = 1.0
    axes: tuple[int, ...] = (2,)

    def __post_init__(self) -> None:
        _check_nonnegative("rms", self.rms)
        _require(
            _is_real(self.centre_hz) and self.centre_hz > 0,
            f"centre_hz must be > 0 Hz, got {self.centre_hz}",
        )
        _require(
            _is_real(self.bandwidth_hz) and 0 < self.bandwidth_hz <= 2 * self.centre_hz,
            f"bandwidth_hz must be in (0, 2 * centre_hz], got {self.bandwidth_hz}",
        )
        axes = tuple(self.axes)
        ok = len(axes) > 0 and len(set(axes)) == len(axes) and all(a in (0, 1, 2) for a in axes)
        _require(ok, f"axes must be distinct sensor axes from (0, 1, 2), got {self.axes}")
        object.__setattr__(self, "axes", tuple(int(a) for a in axes))

    @property
    def top_hz(self) -> float:
        """Upper edge of the band, Hz."""
        return self.centre_hz + self.bandwidth_hz / 2


@dataclass(frozen=True)
class _Spec:
    """One sensor's noise, SI: density, random walk, turn-on std, range, bits (None = no ADC)."""

    density: float
    random_walk: float
    bias_std: float
    full_scale: float
    bits: int | None


@dataclass(frozen=True)
class ImuNoise:
    """BMI055 noise, ranges and ADC in SI and continuous-time (Kalibr/EuRoC) units.

    accel_noise_density: m/s^2/sqrt(Hz); datasheet 150 ug/sqrt(Hz).
    gyro_noise_density: rad/s/sqrt(Hz); datasheet 0.014 deg/s/sqrt(Hz).
    accel_random_walk: bias random walk, m/s^3/sqrt(Hz); not in the datasheet (see below).
    gyro_random_walk: bias random walk, rad/s^2/sqrt(Hz); not in the datasheet (see below).
    accel_bias_std: turn-on bias std per axis, m/s^2; datasheet zero-g offset +-70 mg typical.
    gyro_bias_std: turn-on bias std per axis, rad/s; datasheet zero-rate offset +-1 deg/s.
    accel_range_g: +- range, g, one of ACCEL_RANGES_G; the D435i runs at 4 g.
    gyro_range_dps: +- range, deg/s, one of GYRO_RANGES_DPS; the D435i runs at 2000 deg/s.
    accel_bits, gyro_bits: ADC resolution over the whole range (12 and 16), or None for no
        quantization (values are still clipped to +- range).
    jitter_std_s: timestamp jitter std, s (clipped to a quarter sample period).
    vibration: optional band-limited accelerometer vibration, sensor frame; None = off.

    Random walks: an Allan-variance fit of a static D435i gave about 6e-5 m/s^3/sqrt(Hz) and
    2.4e-6 rad/s^2/sqrt(Hz); VIO users of the D435i run Kalibr values of 1e-4..1e-3 and
    1e-5..1e-4. The defaults, 2e-4 and 2e-5, sit at the low end of those, 3x and 8x the
    static fit, leaving room for the temperature drift of the offsets on a sunlit deck.
    Turn-on biases take the datasheet's typical offsets as 1 std (a D435i's factory-uncorrected
    accelerometer biases of a few tens of mg, as rs-imu-calibration reports, fit that).
    """

    accel_noise_density: float = 150e-6 * STANDARD_GRAVITY
    gyro_noise_density: float = math.radians(0.014)
    accel_random_walk: float = 2.0e-4
    gyro_random_walk: float = 2.0e-5
    accel_bias_std: float = 0.070 * STANDARD_GRAVITY
    gyro_bias_std: float = math.radians(1.0)
    accel_range_g: float = 4.0
    gyro_range_dps: float = 2000.0
    accel_bits: int | None = 12
    gyro_bits: int | None = 16
    jitter_std_s: float = 20e-6
    vibration: Vibration | None = None

    def __post_init__(self) -> None:
        for name in (
            "accel_noise_density", "gyro_noise_density", "accel_random_walk",
            "gyro_random_walk", "accel_bias_std", "gyro_bias_std", "jitter_std_s",
        ):  # fmt: skip
            _check_nonnegative(name, getattr(self, name))
        _check_choice("accel_range_g", self.accel_range_g, ACCEL_RANGES_G)
        _check_choice("gyro_range_dps", self.gyro_range_dps, GYRO_RANGES_DPS)
        _check_bits("accel_bits", self.accel_bits)
        _check_bits("gyro_bits", self.gyro_bits)
        _require(
            self.vibration is None or isinstance(self.vibration, Vibration),
            f"vibration must be a Vibration or None, got {type(self.vibration).__name__}",
        )

    @property
    def accel_range(self) -> float:
        """Accelerometer +- range, m/s^2."""
        return self.accel_range_g * STANDARD_GRAVITY

    @property
    def gyro_range(self) -> float:
        """Gyroscope +- range, rad/s."""
        return math.radians(self.gyro_range_dps)

    @property
    def accel_step(self) -> float | None:
        """Accelerometer quantization step, m/s^2 (2 * range / 2**bits); None without ADC."""
        return _step(self.accel_range, self.accel_bits)

    @property
    def gyro_step(self) -> float | None:
        """Gyroscope quantization step, rad/s (2 * range / 2**bits); None without ADC."""
        return _step(self.gyro_range, self.gyro_bits)

    def sensor_yaml_fields(self, rate_hz: float) -> dict[str, float]:
        """The four EuRoC imu0/sensor.yaml noise fields for a stream written at rate_hz.

        rate_hz: rate of the written stream, Hz, > 0.
        returns: gyroscope_noise_density (rad/s/sqrt(Hz)), gyroscope_random_walk
            (rad/s^2/sqrt(Hz)), accelerometer_noise_density (m/s^2/sqrt(Hz)),
            accelerometer_random_walk (m/s^3/sqrt(Hz)). The densities include the white
            quantization noise, step^2 / 12 per sample at rate_hz (what an Allan-variance
            calibration of the stream would find: +2.8 % on the accelerometer at 250 Hz);
            the vibration, not white, is left out.
        """
        _require(_is_real(rate_hz) and rate_hz > 0, f"rate_hz must be > 0 Hz, got {rate_hz}")
        gyro = _effective_density(self.gyro_noise_density, self.gyro_step, rate_hz)
        accel = _effective_density(self.accel_noise_density, self.accel_step, rate_hz)
        return {
            "gyroscope_noise_density": gyro,
            "gyroscope_random_walk": float(self.gyro_random_walk),
            "accelerometer_noise_density": accel,
            "accelerometer_random_walk": float(self.accel_random_walk),
        }

    def _spec(self, sensor: int) -> _Spec:
        """The noise of one sensor (_ACCEL or _GYRO) in SI."""
        if sensor == _ACCEL:
            return _Spec(
                self.accel_noise_density, self.accel_random_walk, self.accel_bias_std,
                self.accel_range, self.accel_bits,
            )  # fmt: skip
        return _Spec(
            self.gyro_noise_density, self.gyro_random_walk, self.gyro_bias_std,
            self.gyro_range, self.gyro_bits,
        )  # fmt: skip


@dataclass(frozen=True, eq=False)
class ImuStream:
    """One sensor's samples at its own rate, sensor frame S; arrays read-only.

    t_ns: timestamps, int64 ns, strictly increasing, shape (n,): t[0] + k / rate plus the
        jitter (so the first may precede t[0] by up to a quarter period).
    values: the noisy reading, rad/s (gyro) or m/s^2 (accel, specific force), shape (n, 3).
    bias: the true bias (turn-on + random walk) at each sample, same units, shape (n, 3).
    clean: the true value at each sample (period-averaged), same units, shape (n, 3).
    rate_hz: the sensor's rate, Hz.
    """

    t_ns: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    bias: np.ndarray = field(repr=False)
    clean: np.ndarray = field(repr=False)
    rate_hz: float


@dataclass(frozen=True, eq=False)
class ImuTable:
    """One EuRoC imu0/data.csv table: both sensors in each row, sensor frame S; read-only.

    t_ns: timestamps, int64 ns, shape (n,).
    angular_rate: w_RS_S, rad/s, shape (n, 3).
    specific_force: a_RS_S, m/s^2, shape (n, 3).
    rate_hz: the row rate, Hz.
    """

    t_ns: np.ndarray = field(repr=False)
    angular_rate: np.ndarray = field(repr=False)
    specific_force: np.ndarray = field(repr=False)
    rate_hz: float


@dataclass(frozen=True, eq=False)
class ImuStreams:
    """What ``ImuModel.sample`` returns: the accelerometer and gyroscope streams."""

    accel: ImuStream
    gyro: ImuStream

    @staticmethod
    def join(pieces: "list[ImuStreams]") -> "ImuStreams":
        """Consecutive pieces (from ImuSampler.feed) as one ImuStreams."""
        def cat(name: str) -> ImuStream:
            parts = [getattr(p, name) for p in pieces]
            arrays = (_readonly(np.concatenate([getattr(p, f) for p in parts]))
                      for f in ("t_ns", "values", "bias", "clean"))
            return ImuStream(*arrays, rate_hz=parts[0].rate_hz)
        return ImuStreams(cat("accel"), cat("gyro"))

    def combined(self, rate_hz: float, clean: bool = False) -> ImuTable:
        """Both sensors on one sensor's timestamps, as in EuRoC's imu0/data.csv.

        rate_hz: the accel rate (gyro linearly interpolated onto accel stamps) or the gyro
            rate (accel interpolated onto gyro stamps), Hz; others raise ValueError. Rows
            beyond the other stream's first or last stamp (at most one period) hold its end
            value. Interpolating white noise lowers its variance by 1/2..1 (2/3 on average).
        clean: take the clean values instead of the noisy ones.
        """
        rates = (self.accel.rate_hz, self.gyro.rate_hz)
        _require(rate_hz in rates, f"rate_hz must be one of {rates} (accel, gyro), got {rate_hz}")
        on_accel = rate_hz == self.accel.rate_hz
        base, other = (self.accel, self.gyro) if on_accel else (self.gyro, self.accel)
        pick = (lambda s: s.clean) if clean else (lambda s: s.values)
        moved = interp_rows(base.t_ns, other.t_ns, pick(other))
        accel, gyro = (pick(base), moved) if on_accel else (moved, pick(base))
        return ImuTable(base.t_ns, _readonly(gyro), _readonly(accel), float(base.rate_hz))


@dataclass(frozen=True, eq=False)
class ImuModel:
    """The D435i's IMU: noise, rates and sensor frame.

    noise: ImuNoise (BMI055 defaults).
    accel_hz: accelerometer rate, Hz, one of ACCEL_RATES_HZ (250 default, 62.5).
    gyro_hz: gyroscope rate, Hz, one of GYRO_RATES_HZ (400 default, 200).
    axes: sensor-from-site rotation, 3x3 proper orthonormal (row i = sensor axis i in the site
        frame; v_S = axes @ v_site); default Z_DOWN_AXES (the paper's z down), SITE_AXES = none.
    anti_alias: average the truth over one sample period centred on each sample (zero phase,
        nulls at multiples of the rate; the window shrinks symmetrically at the ends of t);
        False takes the linear interpolant at the sample instant.
    """

    noise: ImuNoise = field(default_factory=ImuNoise)
    accel_hz: float = 250.0
    gyro_hz: float = 400.0
    axes: np.ndarray = Z_DOWN_AXES
    anti_alias: bool = True

    def __post_init__(self) -> None:
        kind = type(self.noise).__name__
        _require(isinstance(self.noise, ImuNoise), f"noise must be an ImuNoise, got {kind}")
        _check_choice("accel_hz", self.accel_hz, ACCEL_RATES_HZ)
        _check_choice("gyro_hz", self.gyro_hz, GYRO_RATES_HZ)
        object.__setattr__(self, "axes", _rotation(self.axes))
        vib = self.noise.vibration
        _require(
            vib is None or vib.top_hz < self.accel_hz / 2,
            f"noise.vibration band must lie below the accel Nyquist {self.accel_hz / 2} Hz, "
            f"got top {vib.top_hz if vib else 0} Hz",
        )

    def sample(
        self,
        t: np.ndarray,
        specific_force: np.ndarray,
        angular_rate: np.ndarray,
        seed: int | np.random.SeedSequence,
    ) -> ImuStreams:
        """Clean and noisy accelerometer and gyroscope streams from a finely sampled truth.

        t: time, s, shape (N,), N >= 2, uniformly spaced (e.g. the 1 kHz physics).
        specific_force: true specific force, m/s^2, IMU site frame, shape (N, 3).
        angular_rate: true angular rate, rad/s, IMU site frame, shape (N, 3).
        seed: int >= 0 or SeedSequence (not consumed: the same one gives the same streams).
        returns: ImuStreams; each sensor samples at t[0] + k / rate for every k with
            k / rate <= t[-1] - t[0], values in the sensor frame. The same, bit for bit, as
            feeding the truth to ``sampler(seed)`` in pieces of any length.
        """
        _time_base(t)  # the whole time base is checked at once here
        return self.sampler(seed).feed(t, specific_force, angular_rate, final=True)

    def sampler(self, seed: int | np.random.SeedSequence) -> "ImuSampler":
        """A streaming sampler: ``ImuSampler.feed`` the truth piece by piece."""
        return ImuSampler(self, seed)


class ImuSampler:
    """``ImuModel.sample`` for a truth that arrives in pieces (a long run, streamed).

    feed(t, specific_force, angular_rate, final) takes the next piece (consecutive, the same
    uniform step) and returns the samples completed so far: every sensor works in fixed
    blocks of BLOCK_S seconds of its own samples, and a block is produced once the truth
    covers its last anti-aliasing window (at ``final``, the rest). Each block's noise comes
    from its own seed child and its resampling from the truth around it alone, so the
    output does not depend on how the truth was cut; memory holds about one block.
    """

    BLOCK_S = 8.0

    def __init__(self, model: ImuModel, seed: int | np.random.SeedSequence) -> None:
        root = _seed_sequence(seed)
        self.model = model
        self._sensors = [_SensorState(model, _ACCEL, model.accel_hz, _child(root, _ACCEL)),
                         _SensorState(model, _GYRO, model.gyro_hz, _child(root, _GYRO))]
        self._t0: float | None = None
        self._t0_ns = 0
        self._step = 0.0
        self._tau = np.empty(0)
        self._truth = [np.empty((0, 3)), np.empty((0, 3))]
        self._done = False

    def feed(self, t: np.ndarray, specific_force: np.ndarray, angular_rate: np.ndarray,
             final: bool = False) -> ImuStreams:
        """Take the next piece of the truth (shapes as in ImuModel.sample); return the new
        samples of both sensors (possibly none); ``final`` marks the last piece."""
        _require(not self._done, "feed after the final piece")
        t = np.asarray(t, dtype=float)
        _require(t.ndim == 1, f"t must be 1-D with >= 2 samples, got shape {t.shape}")
        _require(bool(np.all(np.isfinite(t))), "t must be finite")
        f = _motion("specific_force", specific_force, t.size)
        w = _motion("angular_rate", angular_rate, t.size)
        if self._t0 is None and t.size:
            self._t0, self._t0_ns = float(t[0]), int(np.rint(t[0] * 1e9))
        if t.size:
            self._append(t - self._t0, f, w)
        if final:
            _require(self._tau.size >= 2, f"t must be 1-D with >= 2 samples, got shape {t.shape}")
            self._done = True
        end = self._tau[-1] if self._tau.size else 0.0
        out = [s.produce(self._tau, self._truth[k], end, final, self._t0_ns)
               for k, s in enumerate(self._sensors)]
        self._trim()
        return ImuStreams(*out)

    def _append(self, tau: np.ndarray, f: np.ndarray, w: np.ndarray) -> None:
        joined = np.concatenate([self._tau[-1:], tau])
        steps = np.diff(joined)
        _require(bool(np.all(steps > 0)), "t must be strictly increasing")
        if not self._step and joined.size >= 2:
            self._step = (joined[-1] - joined[0]) / (joined.size - 1)
        if self._step:
            worst = float(np.max(np.abs(steps - self._step))) if steps.size else 0.0
            _require(worst <= _UNIFORM_RTOL * self._step, f"t must be uniformly sampled: a step "
                     f"differs from the mean {self._step:g} s by {worst:g} s")
        self._tau = np.concatenate([self._tau, tau])
        self._truth = [np.concatenate([self._truth[0], f]), np.concatenate([self._truth[1], w])]

    def _trim(self) -> None:
        """Drop truth no pending block needs (keeps the node at or before each window start)."""
        if self._tau.size < 2:
            return
        need = min(s.next_start_s() for s in self._sensors)
        keep = max(0, int(np.searchsorted(self._tau, need, side="right")) - 2)
        if keep:
            self._tau = self._tau[keep:]
            self._truth = [a[keep:] for a in self._truth]


class _SensorState:
    """One sensor of an ImuSampler: its block counter, bias random walk and noise sources."""

    def __init__(self, model: ImuModel, sensor: int, rate: float, ss: np.random.SeedSequence):
        self.model, self.sensor, self.rate, self.ss = model, sensor, float(rate), ss
        self.spec = model.noise._spec(sensor)
        self.width = 1.0 / rate if model.anti_alias else 0.0
        self.block = max(1, int(round(ImuSampler.BLOCK_S * rate)))
        self.next_block = 0
        self.turn_on = _rng(ss, _TURN_ON).normal(0.0, self.spec.bias_std, 3)
        self.walk = np.zeros(3)
        vib = model.noise.vibration
        self.vibration = None
        if sensor == _ACCEL and vib is not None and vib.rms > 0:
            self.vibration = (vib, _vibration_source(vib, _rng(ss, _VIBRATION)))

    def next_start_s(self) -> float:
        """Time (s from t[0]) where the next block's first window starts."""
        return self.next_block * self.block / self.rate - self.width / 2

    def produce(self, tau: np.ndarray, truth: np.ndarray, end: float, final: bool,
                t0_ns: int) -> ImuStream:
        """The blocks the truth on tau (s from t[0], ending at ``end``) now completes."""
        total = math.floor(end * self.rate + 1e-9) + 1 if final else None
        pieces = []
        while True:
            k0 = self.next_block * self.block
            k1 = k0 + self.block
            if final:
                k1 = min(k1, total)
                if k0 >= total:
                    break
            elif (k1 - 1) / self.rate + self.width / 2 > end:
                break
            pieces.append(self._block(tau, truth, end, k0, k1, t0_ns))
            self.next_block += 1
        if not pieces:
            empty = np.empty((0, 3))
            pieces = [(np.empty(0, dtype=np.int64), empty, empty, empty)]
        arrays = (_readonly(np.concatenate(parts)) for parts in zip(*pieces))
        return ImuStream(*arrays, rate_hz=self.rate)

    def _block(self, tau, truth, end, k0, k1, t0_ns):
        """(t_ns, values, bias, clean) of samples k0 .. k1 - 1 (block self.next_block)."""
        b, m, rate, spec = self.next_block, k1 - k0, self.rate, self.spec
        t_k = np.arange(k0, k1) / rate
        half = self.width / 2
        j0 = max(0, int(np.searchsorted(tau, t_k[0] - half, side="right")) - 1)
        j1 = min(tau.size - 1, int(np.searchsorted(tau, t_k[-1] + half, side="left")))
        j1 = max(j1, j0 + 1)
        # Resampling is linear, so rotating its output equals resampling the rotated truth.
        clean = _resample(tau[j0:j1 + 1], truth[j0:j1 + 1], t_k, self.width, end) @ self.model.axes.T
        steps = _rng(_child(self.ss, _WALK), b).normal(0.0, spec.random_walk / math.sqrt(rate),
                                                       (self.block, 3))[:m]
        if b == 0:
            steps[0] = 0.0
        walk = np.cumsum(np.concatenate([self.walk[None], steps]), axis=0)[1:]
        self.walk = walk[-1].copy()
        bias = self.turn_on + walk
        white = _rng(_child(self.ss, _WHITE), b).normal(0.0, spec.density * math.sqrt(rate),
                                                        (self.block, 3))[:m]
        disturbed = clean + bias + white
        if self.vibration is not None:
            vib, source = self.vibration
            disturbed[:, list(vib.axes)] += source.at(t_k)
        values = _digitize(disturbed, spec.full_scale, spec.bits)
        jitter = _rng(_child(self.ss, _JITTER), b).normal(0.0, self.model.noise.jitter_std_s,
                                                          self.block)[:m]
        t_ns = t0_ns + _stamp_offsets_ns(t_k, rate, jitter)
        return t_ns, values, bias, clean


# --- sampling ---------------------------------------------------------------------------


def _resample(tau: np.ndarray, y: np.ndarray, t_k: np.ndarray, width: float,
              end: float) -> np.ndarray:
    """y's linear interpolant averaged over t_k +- width/2 (shrunk to fit in [0, end], the
    whole truth's span; tau, a stretch of it, covers the windows), (n, 3)."""
    origin = y[0]
    y = y - origin  # keeps the running integral small
    if width == 0.0:
        return _interpolant(tau, y, t_k) + origin
    half = np.clip(np.minimum(t_k, end - t_k), 0.0, width / 2)  # shrunk at the ends
    running = _running_integral(tau, y)
    integral = _integral(tau, y, running, t_k + half) - _integral(tau, y, running, t_k - half)
    span = 2.0 * half[:, None]
    out = integral / np.where(span > 0, span, 1.0)
    ends = half == 0  # no window left: the value at the instant
    out[ends] = _interpolant(tau, y, t_k[ends])
    return out + origin


def _locate(tau: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Interval index i, offset s = x - tau[i] and length h of the grid interval holding x."""
    i = np.clip(np.searchsorted(tau, x, side="right") - 1, 0, tau.size - 2)
    return i, (x - tau[i])[:, None], (tau[i + 1] - tau[i])[:, None]


def _interpolant(tau: np.ndarray, y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Piecewise-linear y (rows on tau) at x, (len(x), 3)."""
    i, s, h = _locate(tau, x)
    return y[i] + (y[i + 1] - y[i]) * (s / h)


def _running_integral(tau: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Trapezoid integral of y from tau[0] to each node of tau, (len(tau), 3)."""
    trapezoids = 0.5 * (y[1:] + y[:-1]) * np.diff(tau)[:, None]
    return np.concatenate([np.zeros((1, 3)), np.cumsum(trapezoids, axis=0)])


def _integral(tau: np.ndarray, y: np.ndarray, running: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Exact integral of the piecewise-linear y from tau[0] to x, (len(x), 3)."""
    i, s, h = _locate(tau, x)
    return running[i] + y[i] * s + 0.5 * (y[i + 1] - y[i]) * (s * s / h)


# --- noise ------------------------------------------------------------------------------


def _vibration_source(vib: Vibration, rng: np.random.Generator):
    """The vibration's BandNoise: one channel per selected axis, flat over its band."""
    from .bandnoise import BandNoise

    low = max(0.0, vib.centre_hz - vib.bandwidth_hz / 2)
    return BandNoise.draw([vib.rms] * len(vib.axes), low, vib.top_hz, rng)


def _digitize(x: np.ndarray, full_scale: float, bits: int | None) -> np.ndarray:
    """Clip to +-full_scale and round to the ADC code (two's complement: -R .. R - step)."""
    if bits is None:
        return np.clip(x, -full_scale, full_scale)
    step = 2.0 * full_scale / 2**bits
    codes = np.clip(np.rint(x / step), -(2 ** (bits - 1)), 2 ** (bits - 1) - 1)
    return codes * step


def _stamp_offsets_ns(t_k: np.ndarray, rate: float, jitter: np.ndarray) -> np.ndarray:
    """Sample instants t_k (s) plus jitter clipped to a quarter period, int64 ns from t[0]."""
    limit = _JITTER_CLIP / rate
    return np.rint((t_k + np.clip(jitter, -limit, limit)) * 1e9).astype(np.int64)


def _effective_density(density: float, step: float | None, rate_hz: float) -> float:
    """White density with the quantization noise step^2/12 per sample at rate_hz folded in."""
    quantization = 0.0 if step is None else step * step / (12.0 * rate_hz)
    return float(math.sqrt(density * density + quantization))


def _step(full_scale: float, bits: int | None) -> float | None:
    """ADC step over the whole range, 2 * full_scale / 2**bits; None without ADC."""
    return None if bits is None else 2.0 * full_scale / 2**bits


def interp_rows(x_ns: np.ndarray, xp_ns: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """fp (rows at xp_ns) linearly interpolated to x_ns per column, ends held, (len(x), 3)."""
    origin = xp_ns[0]
    x, xp = (x_ns - origin).astype(float), (xp_ns - origin).astype(float)
    return np.column_stack([np.interp(x, xp, fp[:, j]) for j in range(fp.shape[1])])


# --- seeds ------------------------------------------------------------------------------


def _seed_sequence(seed: int | np.random.SeedSequence) -> np.random.SeedSequence:
    """The root SeedSequence of an int >= 0 or a SeedSequence (used as is)."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        _require(seed >= 0, f"seed must be >= 0, got {seed}")
        return np.random.SeedSequence(int(seed))
    raise TypeError(f"seed must be an int or numpy.random.SeedSequence, got {type(seed).__name__}")


def _child(parent: np.random.SeedSequence, index: int) -> np.random.SeedSequence:
    """Child `index` of parent, as a fresh parent.spawn() would give, without spawning."""
    return np.random.SeedSequence(
        parent.entropy, spawn_key=(*parent.spawn_key, index), pool_size=parent.pool_size
    )


def _rng(parent: np.random.SeedSequence, index: int) -> np.random.Generator:
    """PCG64 Generator on child `index` of parent."""
    return np.random.default_rng(_child(parent, index))


# --- validation -------------------------------------------------------------------------


def _time_base(t: np.ndarray) -> tuple[np.ndarray, int]:
    """(t - t[0] in s, t[0] in int ns) after checking t is 1-D, finite and uniform."""
    t = np.asarray(t, dtype=float)
    _require(t.ndim == 1 and t.size >= 2, f"t must be 1-D with >= 2 samples, got shape {t.shape}")
    _require(bool(np.all(np.isfinite(t))), "t must be finite")
    tau = t - t[0]
    steps = np.diff(tau)
    _require(bool(np.all(steps > 0)), "t must be strictly increasing")
    mean_step = tau[-1] / (tau.size - 1)
    worst = float(np.max(np.abs(steps - mean_step)))
    _require(
        worst <= _UNIFORM_RTOL * mean_step,
        f"t must be uniformly sampled: a step differs from the mean {mean_step:g} s by {worst:g} s",
    )
    return tau, int(np.rint(t[0] * 1e9))


def _motion(name: str, x: np.ndarray, n: int) -> np.ndarray:
    """x as a finite float (n, 3) array, or ValueError naming the field."""
    x = np.asarray(x, dtype=float)
    _require(x.shape == (n, 3), f"{name} must have shape ({n}, 3) to match t, got {x.shape}")
    _require(bool(np.all(np.isfinite(x))), f"{name} must be finite")
    return x


def _rotation(axes) -> np.ndarray:
    """axes as a read-only 3x3 proper rotation, or ValueError."""
    r = np.array(axes, dtype=float)
    finite = r.shape == (3, 3) and bool(np.all(np.isfinite(r)))
    _require(finite, f"axes must be a finite 3x3 matrix, got shape {r.shape}")
    orthonormal = np.allclose(r @ r.T, np.eye(3), atol=1e-9) and np.linalg.det(r) > 0
    _require(bool(orthonormal), "axes must be a proper rotation (orthonormal rows, det +1)")
    return _readonly(r)


def _check_nonnegative(name: str, value: float) -> None:
    """ValueError unless value is a finite real >= 0."""
    ok = _is_real(value) and math.isfinite(value) and value >= 0
    _require(ok, f"{name} must be finite and >= 0, got {value}")


def _check_choice(name: str, value: float, allowed: tuple[float, ...]) -> None:
    """ValueError unless value is one of allowed."""
    ok = _is_real(value) and float(value) in allowed
    _require(ok, f"{name} must be one of {allowed}, got {value}")


def _check_bits(name: str, bits: int | None) -> None:
    """ValueError unless bits is None or an int in [2, 32]."""
    is_int = isinstance(bits, (int, np.integer)) and not isinstance(bits, bool)
    ok = bits is None or (is_int and 2 <= bits <= 32)
    _require(ok, f"{name} must be None or an int in [2, 32], got {bits}")


def _is_real(value) -> bool:
    """True for an int or float that is not a bool."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _require(condition: bool, message: str) -> None:
    """ValueError(message) unless condition."""
    if not condition:
        raise ValueError(message)


def _readonly(a: np.ndarray) -> np.ndarray:
    """a with its writeable flag cleared."""
    a.setflags(write=False)
    return a
