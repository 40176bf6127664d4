"""The project's constants: the paper's units at the edge in SI, the paper's g, and the FMUs' fixed sizes and input
limits. Every other module takes them from here."""
import math

RPM = 2 * math.pi / 60  # [rad/s] per rpm
MAH = 3.6  # [C] per mAh
PER_HOUR = 1 / 3600  # [1/s] per 1/h
MINUTE = 60.0  # [s] per min
G = 9.8  # [m/s2]: the paper's g: a mass given for a weight, and its kg of maximum load (reproduces Table IV)
PITCH_MAX = 1.5  # [rad]: the pitch input is clamped to [0, PITCH_MAX], short of pi/2
CLIMB_RATE_MAX = 50.0  # [m/s]: climb_rate is allowed in [-CLIMB_RATE_MAX, CLIMB_RATE_MAX]
ROTORS = 8  # rotors the rotor-level FMU has variables for: up to an octocopter; those above vehicle.rotor_count are idle
