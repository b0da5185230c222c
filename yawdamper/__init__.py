"""yawdamper: yaw damper design for airplanes with fuel sloshing in swept wing tanks."""

from .errors import InconclusiveError, InputError, TrimError, YawdamperError
from .io import load_plant, plant_from_dict
from .lateral import abzug1996_matrices, airframe_model, consistent_matrices, lateral_model
from .plant import (FlightCondition, Geometry, LateralCoefficients, LongitudinalCoefficients,
                    MassProperties, Plant, Propulsion, SloshOptions, Tank, with_dihedral, with_fill,
                    with_flight_path, with_tank, without_fuel)
from .slosh import (SloshElement, linear_travel_range, max_travel_range, slosh_elements,
                    slosh_frequency, slosh_mass_fraction, steady_fuel_shift)
from .derivatives import dimensional_lateral, prime, rotate_lateral

__version__ = "0.1.0"
