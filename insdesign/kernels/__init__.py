"""Compiled kernels: the one home of insdesign's compiled (numba) code.

Every function that numba compiles lives in a module of this package, made with the
package's one policy (:func:`insdesign.kernels.policy.jit`: ``cache=True``,
``nogil=True``, no fallback). The layer sits below the models: a kernel takes arrays and
scalars, may use the constants and scalar formulas of :mod:`insdesign.core`, and imports
no model or analysis; the models and analyses prepare its arguments, call it, and state
the equations it implements.

=============================================  ============================================
:mod:`~insdesign.kernels.policy`               :func:`~insdesign.kernels.policy.jit`, the
                                               checked on-disk cache,
                                               :func:`~insdesign.kernels.policy.interruptible`
:mod:`~insdesign.kernels.earth`                WGS-84 scalars (radii, gravity, Earth and
                                               transport rates, ``nav_terms``), inlined
:mod:`~insdesign.kernels.quaternion`           quaternion scalars (product, rotations,
                                               rotation vectors), inlined
:mod:`~insdesign.kernels.strapdown`            the mechanisation's step loop and the baro loop
:mod:`~insdesign.kernels.trajectory`           the profile's kinematics, RK4 position,
                                               Hermite interpolation
:mod:`~insdesign.kernels.imu`                  synthesis of the block's increments; sensor
                                               errors added to them
:mod:`~insdesign.kernels.rotation`             the piecewise rotation laws (lagged,
                                               trapezoidal, indexing, tabulated)
:mod:`~insdesign.kernels.discretization`       the error model's ``expm`` and step
                                               quadrature (``NAV_BLOCK`` states)
:mod:`~insdesign.kernels.covariance`           the covariance propagation (8)
:mod:`~insdesign.kernels.montecarlo`           the linear Monte Carlo runs' propagation
:mod:`~insdesign.kernels.objective`            the navigation objective's pass over the grid
                                               and its backward sweep
:mod:`~insdesign.kernels.gyrocompass`          the alignment filter of a candidate law
=============================================  ============================================

The scalar kernels of :mod:`~insdesign.kernels.earth` and
:mod:`~insdesign.kernels.quaternion` compile formulas whose one home is
:mod:`insdesign.core.earth` and :mod:`insdesign.core.frames`, written in plain arithmetic that
works on floats and arrays alike; the loops inline them (``jit(inline=True)``).
"""
