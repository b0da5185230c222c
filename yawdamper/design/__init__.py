"""Yaw damper design tools: root loci, stability margins, criteria, envelopes, schedules, specs."""

from .rlocus import (Asymptotes, RootLocus, asymptotes, dihedral_locus, fuel_fraction_locus,
                     fuel_mass_locus, gain_locus, loop_zeros, parameter_locus, slosh_damping_locus,
                     tank_length_locus, tank_position_locus, track_branches)
from .margins import (DiskMargin, FrequencyResponse, GainMargin, LoopMargins, PhaseMargin,
                      frequency_grid, frequency_response, loop_margins)
from .criteria import (CriterionResult, HQAssessment, MarginRequirement, hq_levels, load_criteria,
                       margin_results)
from .envelope import Envelope, fuel_state, plant_at
from .spec import CriteriaSpec, Design, GainSchedule, design_from_dict, load_design
from .evaluate import EnvelopeEvaluation, PointEvaluation, evaluate_envelope, evaluate_point
from .schedule import (ObjectiveSettings, RobustFit, ScheduleComparison, SweepResult, compare_schedule,
                       fit_schedule, robust_schedule, schedule_to_dict, schedule_to_jsbsim,
                       schedule_to_statefbk, schedule_to_toml, scheduled_design, sweep)
