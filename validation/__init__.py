"""The harness around the FMUs: it drives them with fmpy (:mod:`.fmu`) through the paper's four problems for any
vehicle file (:mod:`.paper.fmu_problems`) and compares them with the published tables (:mod:`.paper.report`); it plans
missions (:mod:`.planning`), sweeps designs (:mod:`.design`), replays and fits flights (:mod:`.campaign`,
:mod:`.logfit`), runs systems of FMUs (:mod:`.system`), and is the command line ``multicopter`` (``python -m
validation``). docs/development.md lists its layers.
"""
