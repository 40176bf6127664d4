"""Validation harness: drives build/MulticopterPropulsion.fmu with fmpy.

The paper's four problems for any vehicle file (:mod:`.problems`), the
comparison with the published tables (:mod:`.report`), and a command line
(``python -m validation``).
"""
