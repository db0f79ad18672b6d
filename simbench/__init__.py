"""simbench: a simulation test bench for USV stereo obstacle detection through the water surface.

Layers (DESIGN.md section 2): ``wave`` (sea spectra and wave fields), ``scenes`` (hull in
MuJoCo, IMU, obstacle layouts), ``render`` (Mitsuba 3 stereo through water), ``algorithms``
(the paper's methods, pure numpy) and ``bench`` (experiments, scoring, datasets).
Importing ``simbench`` imports none of the heavy back ends.
"""

__version__ = "0.1.0"
