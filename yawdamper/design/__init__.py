"""Yaw damper design tools: root loci, stability margins (and criteria, schedules, specs)."""

from .rlocus import (Asymptotes, RootLocus, asymptotes, dihedral_locus, fuel_fraction_locus,
                     fuel_mass_locus, gain_locus, loop_zeros, parameter_locus, slosh_damping_locus,
                     tank_length_locus, tank_position_locus, track_branches)
from .margins import (DiskMargin, FrequencyResponse, GainMargin, LoopMargins, PhaseMargin,
                      frequency_grid, frequency_response, loop_margins)
