"""The peer value of ``tests/test_strapdown.py``: the same case flown in pyins.

0.01 deg/h on the north gyro, stationary at 55 deg N, sea level, 3 h at 20 Hz, no rotation,
no other error, altitude held (pyins' ``with_altitude=False``; insdesign's stationary
profile damps its vertical channel by the baro loop). pyins (https://github.com/nmayorov/pyins,
MIT) is not a dependency of insdesign and this script is not run by the tests. To run it,
put pyins' source on the path without installing it anywhere shared::

    git clone https://github.com/nmayorov/pyins /tmp/pyins && git -C /tmp/pyins checkout 8377ede
    PYTHONPATH=/tmp/pyins python tests/_peer_pyins.py

(it needs numpy, scipy, pandas and numba, as insdesign does). At pyins commit 8377ede
(``pyproject.toml`` version 1.0.1, ``pyins.__version__`` "1.0") it printed, in about 11 s::

    E 2972.25 m  N -916.41 m  horizontal 3110.32 m

pyins' frames are NED and forward-right-down, so its body x at heading 0 is insdesign's
north (``s`` y) gyro.
"""

import numpy as np
from pyins import inertial_sensor, sim, strapdown, transform

RATE = 20.0                                   # [Hz], as the test's imu.rate
dt = 1.0 / RATE
t = np.arange(0.0, 3 * 3600.0 + dt / 2, dt)
lla = np.zeros((len(t), 3))
lla[:, 0] = 55.0                              # [deg, deg, m]
rph = np.zeros((len(t), 3))                   # heading 0: body x (forward) points north
traj, imu = sim.generate_imu(t, lla, rph, sensor_type="increment")
gyro = inertial_sensor.Parameters(bias=[np.deg2rad(0.01) / 3600.0, 0.0, 0.0])  # [rad/s]
imu = inertial_sensor.apply_imu_parameters(imu, "increment", gyro_parameters=gyro)
integrator = strapdown.Integrator(traj.iloc[0], with_altitude=False)
integrator.integrate(strapdown.compute_increments_from_imu(imu, "increment"))
last = transform.compute_state_difference(integrator.trajectory, traj).iloc[-1]
print(f"E {last.east:.2f} m  N {last.north:.2f} m  "
      f"horizontal {np.hypot(last.east, last.north):.2f} m")
