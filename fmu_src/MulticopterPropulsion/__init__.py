"""MulticopterPropulsion, the propulsion FMU, in both its builds: the pythonfmu one (``pythonfmu_slave.py`` beside this
file, FMI 2 Co-Simulation) and the native one (``config.h``, ``policy.c``: FMI 2 and 3, Co-Simulation and Model
Exchange). Its variable table is the model's own, ``multicopter.interface`` (the model checks and names its parameters
by it); what is the FMU's alone is here: its Model Exchange states. ``fmu_build.propulsion`` describes it from them,
``validation.delivery`` ships ``README.md`` and ``reference.toml`` beside it."""

# Model Exchange's continuous states, in the order of the state vector (policy.c's get_states), each with the
# variable that is its derivative
STATES = (("charge_drawn", "battery_current"), ("distance", "ground_speed"))
