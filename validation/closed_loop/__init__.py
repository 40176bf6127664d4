"""The closed-loop examples, each an SSP 1.0 package of FMUs (``validation.ssp`` writes and runs them):
``altitude_hold`` (the propulsion FMU, a vertical-dynamics FMU and an altitude controller) and ``quadrotor`` (the
rotor-level FMU, a rigid body in 6 degrees of freedom and a flight controller). ``python -m validation.closed_loop``
writes either package."""
