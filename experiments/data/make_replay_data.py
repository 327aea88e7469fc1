#!/usr/bin/env python3
"""Writes the synthetic SOP recordings of this folder (see README.md here).

    /usr/bin/python3 experiments/data/make_replay_data.py

fiber_drift.csv      plain CSV t,s1,s2,s3: 60 s of a smoothly wandering SOP
                     (ds/dt = W(t) x s, each component of W an Ornstein-Uhlenbeck
                     process of correlation time 0.5 s, rms SOP speed 1 rad/s — an
                     aerial span in light wind), sampled at irregular instants about
                     10 ms apart (a polarimeter's basic rate of 100 Hz with jitter).
fiber_drift_pax.csv  the first 5 s of the same SOPs in the layout of a Thorlabs
                     PAX1000 long-term export: key/value header lines, a blank line,
                     the header row, ';'-separated rows with the elapsed time as
                     D.HH:MM:SS:mmm and the normalized s1, s2, s3 to 2 decimals (as the
                     instrument's software writes them), the other columns derived.
Deterministic: NumPy's PCG64 with seed 20161216.
"""
import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
rng = np.random.Generator(np.random.PCG64(20161216))

TAU, RMS_SPEED, DURATION, DT_FINE = 0.5, 1.0, 60.0, 1e-4
sigma = RMS_SPEED / math.sqrt(2.0)  # E|W x s|^2 = 2 sigma^2 for isotropic W


def rotate(s, w, h):
    """s rotated by the vector w h (Rodrigues)."""
    v = w * h
    a = np.linalg.norm(v)
    if a == 0.0:
        return s
    k = v / a
    return s * math.cos(a) + np.cross(k, s) * math.sin(a) + k * np.dot(k, s) * (1.0 - math.cos(a))


times = [0.0]
while times[-1] < DURATION:
    times.append(times[-1] + 0.010 + rng.uniform(-0.004, 0.012))
times = np.array(times[:-1])

decay = math.exp(-DT_FINE / TAU)
w = rng.normal(0.0, sigma, 3)
s = np.array([0.0, 0.0, 1.0])
samples, t, i = [], 0.0, 0
while i < len(times):
    if t >= times[i] - 1e-12:
        samples.append(s / np.linalg.norm(s))
        i += 1
        continue
    s = rotate(s, w, DT_FINE)
    w = w * decay + sigma * math.sqrt(1.0 - decay * decay) * rng.normal(0.0, 1.0, 3)
    t += DT_FINE

with open(os.path.join(HERE, "fiber_drift.csv"), "w", encoding="ascii") as f:
    f.write("# synthetic: experiments/data/make_replay_data.py (OU-rate drift, rms 1 rad/s, tau 0.5 s)\n")
    f.write("t,s1,s2,s3\n")
    for ti, si in zip(times, samples):
        f.write(f"{ti:.6f},{si[0]:.9f},{si[1]:.9f},{si[2]:.9f}\n")


def elapsed(t):
    ms = int(round(t * 1000.0))
    return f"{ms // 86400000}.{ms // 3600000 % 24:02d}:{ms // 60000 % 60:02d}:{ms // 1000 % 60:02d}:{ms % 1000:03d}"


header = [
    "Device : ;PAX1000IR2", "Serial Number : ;SYNTHETIC", "Firmware Version : ;1.0.13",
    "Software Version : ;1.3.1907.145", "Wavelength [nm] : ;1550", "Basic Sample Rate [Hz] : ;100",
    "Operating Mode : ;1 revolution for one measurement, 1024 points for FFT", "",
    "Time[date hh:mm:ss] ; Elapsed Time [hh:mm:ss:ms]; Normalized s 1 ; Normalized s 2 ; Normalized s 3 ; "
    "S 0 [mW]; S 1 [mW]; S 2 [mW]; S 3 [mW]; Azimuth[\u00b0] ; Ellipticity[\u00b0] ; DOP[%] ; Power[mW] ; Warning",
]
with open(os.path.join(HERE, "fiber_drift_pax.csv"), "w", encoding="utf-8", newline="\r\n") as f:
    for line in header:
        f.write(line + "\n")
    power = 1.0
    for ti, si in zip(times, samples):
        if ti > 5.0:
            break
        azimuth = 0.5 * math.degrees(math.atan2(si[1], si[0]))
        ellipticity = 0.5 * math.degrees(math.asin(max(-1.0, min(1.0, si[2]))))
        stamp = f"2016-12-16 12:00:{int(ti):02d}.{int(ti * 100) % 100:02d}"
        f.write(f"{stamp};{elapsed(0.054 + ti)};{si[0]:.2f};{si[1]:.2f};{si[2]:.2f};{power:.4g};"
                f"{power * si[0]:.4g};{power * si[1]:.4g};{power * si[2]:.4g};{azimuth:.2f};{ellipticity:.2f};"
                f"99.90;{power:.4g};\n")
