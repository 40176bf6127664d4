"""Readers of the files the harness is given: vehicle files (``vehicles``), propeller data and the calibration
(``propeller_data``), flight logs (``flightlog``), mission files (``mission_file``), sweep files and component
catalogues (``catalogues``), a campaign of recorded flights (``campaign``). Each checks what it reads and says,
naming the file and the value, what is wrong."""
