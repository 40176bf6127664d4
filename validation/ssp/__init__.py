"""SSP 1.0 packages of FMUs: ``writer`` writes them (the SSD with its components, connections and experiment; a
vehicle's parameter set, the .ssv), ``master`` runs one (a fixed-step master over fmpy). The closed-loop examples
built with them are ``validation.closed_loop``'s."""
