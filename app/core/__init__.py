"""The compiled control core: the numeric path of one control period, in numba kernels.

Every kernel here is a pure function of preallocated arrays: state and the
period in, values written into output arrays, no I/O and no Python objects
created. The readable facades in `app.control`, `app.haptics`, `app.model.kinematics`
and `app.model.dynamics` validate the configuration, pack it once into flat arrays
and call these kernels; `app.haptics.loop` composes them into one tick
(docs/controllers.md lists the equations and where each lives).

Compilation happens once per machine and is cached on disk (`app.core.jit`).
`NUMBA_DISABLE_JIT=1` runs the same functions as plain Python for debugging.
"""
