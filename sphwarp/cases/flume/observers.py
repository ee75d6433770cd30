"""The flume's observers: they sample the gauges at their own intervals and append to the run's
:class:`~sphwarp.cases.flume.record.FlumeRecord` (and to run.h5)."""

from __future__ import annotations

import math

from ...observers import Observer, next_multiple
from .record import FlumeRecord


class PointGauges(Observer):
    """Elevation at the point gauges every `interval` s: `record.series`, HDF5 ``gauges/<name>``."""

    def __init__(self, record: FlumeRecord, lines, interval, h5):
        self.record, self.lines, self.interval, self.h5 = record, lines, interval, h5
        for name in record.point_names:
            record.series[name] = ([], [])

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        for name, e in zip(self.record.point_names, eta):
            self.record.series[name][0].append(t)
            self.record.series[name][1].append(float(e))
            if self.h5 is not None:
                self.h5.append(f"gauges/{name}", t, {"elevation": float(e)})
        self.next_time = next_multiple(t, self.interval)


class HeightGauges(Observer):
    """Elevation at the wave-height gauges every `interval` s: `record.height_rows`, HDF5 ``height_gauges``."""

    def __init__(self, record: FlumeRecord, lines, interval, h5):
        self.record, self.lines, self.interval, self.h5 = record, lines, interval, h5

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        self.record.height_rows[0].append(t)
        self.record.height_rows[1].append(eta)
        if self.h5 is not None:
            self.h5.append("height_gauges", t, {"elevation": eta})
        self.next_time = next_multiple(t, self.interval)


class Probes(Observer):
    """Velocity, pressure and coverage at the probes every `interval` s: `record.probe_rows`, HDF5 ``probes/<name>``."""

    def __init__(self, record: FlumeRecord, probes, interval, h5):
        self.record, self.probes, self.interval, self.h5 = record, probes, interval, h5
        for name in record.probe_at:
            record.probe_rows[name] = ([], [], [], [])

    def fire(self, t, steps, dt, view):
        vel, prs, cov = self.probes.sample(view)
        for j, name in enumerate(self.record.probe_at):
            rows = self.record.probe_rows[name]
            for col, val in zip(rows, (t, vel[j], float(prs[j]), float(cov[j]))):
                col.append(val)
            if self.h5 is not None:
                self.h5.append(f"probes/{name}", t, {"velocity": vel[j], "pressure": float(prs[j]),
                                                     "coverage": float(cov[j])})
        self.next_time = next_multiple(t, self.interval)


class Profiles(Observer):
    """Elevation along the flume at the given times: `record.profiles`, HDF5 ``profiles``."""

    def __init__(self, record: FlumeRecord, lines, times, h5):
        self.record, self.lines, self.times, self.h5 = record, lines, list(times), h5
        self.next_time = self.times[0] if self.times else math.inf

    def fire(self, t, steps, dt, view):
        eta = self.lines.sample(view)
        self.record.profiles.append((t, eta))
        if self.h5 is not None:
            self.h5.append("profiles", t, {"elevation": eta})
        self.times = [x for x in self.times if x > t + 1e-12]
        self.next_time = self.times[0] if self.times else math.inf

    def load_state_dict(self, d):
        super().load_state_dict(d)  # the times still to come follow this run's config (its tmax may have grown)
        self.times = [x for x in self.times if x > d["checkpoint_time"] + 1e-12]
        self.next_time = self.times[0] if self.times else math.inf
