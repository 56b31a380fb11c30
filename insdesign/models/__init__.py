"""The models: the physics of a rotating strapdown INS, each a function of a design.

- :mod:`.trajectory` and :mod:`.sea`: the mission's true motion (flight, stationary,
  ship on a sea state);
- :mod:`.imu`: the sensors (:mod:`.imu.spec` the specification, :mod:`.imu.errors` their
  errors and increments, :mod:`.imu.allan` their Allan variance);
- :mod:`.rotation`: the rotation laws of the sensor block and their registry (eqs. 9-13);
- :mod:`.turntable` and :mod:`.limits`: the turntable's bodies, torques and limits;
- :mod:`.strapdown`: the nonlinear mechanisation (eqs. 1-4);
- :mod:`.error_model`: the linearised error model (eqs. 5-7) as python-control systems;
- :mod:`.check`: the design checks that need a model (run by ``insdesign.load_design``).

A new rotation law is a class in :mod:`.rotation` registered with
:func:`~insdesign.models.rotation.register_law` (its design keys in
:mod:`insdesign.design.law_keys`); the optimiser and the report list it from the
registry. Compiled inner loops live in :mod:`insdesign.kernels`. Nothing here imports an
analysis.
"""
