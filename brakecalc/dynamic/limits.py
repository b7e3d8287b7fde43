"""The largest drive the dynamic model accepts (numbers only, so that the CLI's options can show
them without loading the model).

References
----------
.. [1] H. P. Ho, "The influence of braking system component design parameters on pedal force
   and displacement characteristics", PhD thesis, University of Bradford, 2009.
"""

#: Largest pedal force a drive may ask for [N]: a strong driver pushes about 1500 N in a panic
#: stop, the thesis rig's dead weights and robot went to 800 N ([1]_ section 4.5).
MAX_PEDAL_FORCE_N = 2500.0
#: Largest pedal travel a drive may ask for [mm]: a passenger-car pedal has well under this.
MAX_PEDAL_TRAVEL_MM = 250.0
#: Longest drive [s]. The production step is 1 ms and every step's state is kept (the seals'
#: stick/slip and the output need the whole history): 6·10⁵ steps keep a run ≲ 0.5 GB.
MAX_DURATION_S = 600.0
#: Most integration steps (or quasi-static points, or output samples) of one run [-]
MAX_STEPS = 600_000
