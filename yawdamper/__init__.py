"""yawdamper: yaw damper design for airplanes with fuel sloshing in swept wing tanks.

Plant data (SI units, frozen records)
    load_plant, plant_from_dict, Plant, FlightCondition, MassProperties, Geometry,
    LateralCoefficients, LongitudinalCoefficients, Propulsion, SloshOptions, Tank,
    with_tank, with_fill, with_dihedral, with_flight_path, without_fuel
Derivatives
    dimensional_lateral, rotate_lateral, prime
Slosh parameters (Abzug 1996 eqs. 14-16, Graham & Rodriguez 1952)
    slosh_elements, SloshElement, slosh_frequency, slosh_mass_fraction,
    linear_travel_range, max_travel_range, steady_fuel_shift
Linear lateral models (python-control StateSpace with named states)
    lateral_model, airframe_model, abzug1996_matrices, consistent_matrices
Yaw damper loop (module yawdamper.loop)
    RudderServo, YawDamper, closed_loop, loop_transfer
Modes (module yawdamper.modes)
    mode_table, ModeTable, Mode
Errors
    YawdamperError, InputError, TrimError, InconclusiveError

Subpackages: yawdamper.design (root loci, margins, criteria, designs, scheduling),
yawdamper.robust (LMI certificates), yawdamper.nonlinear (6-DOF simulation),
yawdamper.plots (matplotlib), yawdamper.report (design-report).
"""

from .derivatives import dimensional_lateral, prime, rotate_lateral
from .errors import InconclusiveError, InputError, TrimError, YawdamperError
from .io import load_plant, plant_from_dict
from .lateral import abzug1996_matrices, airframe_model, consistent_matrices, lateral_model
from .loop import RudderServo, YawDamper, closed_loop, loop_transfer
from .modes import Mode, ModeTable, mode_table
from .plant import (FlightCondition, Geometry, LateralCoefficients, LongitudinalCoefficients,
                    MassProperties, Plant, Propulsion, SloshOptions, Tank, with_dihedral, with_fill,
                    with_flight_path, with_tank, without_fuel)
from .slosh import (SloshElement, linear_travel_range, max_travel_range, slosh_elements,
                    slosh_frequency, slosh_mass_fraction, steady_fuel_shift)

__version__ = "0.1.0"

__all__ = [
    "load_plant", "plant_from_dict", "Plant", "FlightCondition", "MassProperties", "Geometry",
    "LateralCoefficients", "LongitudinalCoefficients", "Propulsion", "SloshOptions", "Tank",
    "with_tank", "with_fill", "with_dihedral", "with_flight_path", "without_fuel",
    "dimensional_lateral", "rotate_lateral", "prime",
    "slosh_elements", "SloshElement", "slosh_frequency", "slosh_mass_fraction",
    "linear_travel_range", "max_travel_range", "steady_fuel_shift",
    "lateral_model", "airframe_model", "abzug1996_matrices", "consistent_matrices",
    "RudderServo", "YawDamper", "closed_loop", "loop_transfer",
    "mode_table", "ModeTable", "Mode",
    "YawdamperError", "InputError", "TrimError", "InconclusiveError",
]
