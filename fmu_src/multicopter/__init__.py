"""Propulsion-chain model of Shi, Dai, Zhang and Quan (2017).

Pure numerical functions, one module per physical component, and
:mod:`.powertrain`, which ties them into an operating point.  Everything is in SI
units (speeds in rad/s, charge in coulombs, time in seconds); the FMU adapter
converts to the paper's units (rpm, mAh, minutes) at its edge.

References
----------
.. [1] D. Shi, X. Dai, X. Zhang, Q. Quan, "A Practical Performance Evaluation
   Method for Electric Multicopters", IEEE/ASME Trans. Mechatronics 22(3),
   2017, doi:10.1109/TMECH.2017.2675913.
"""

__version__ = "0.2.0"
