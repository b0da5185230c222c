"""Robust (LMI) certificates of the closed loop over a parameter box: proofs, not samples.

Certify, or refute with a witness, that no point of a fuel-fraction x dihedral region (and
of declared uncertain parameters: derivatives, slosh damping and frequency, sloshing mass,
tank axis offset, servo bandwidth, gain scatter) has an unstable closed loop, an aperiodic
divergence faster than the handling-qualities limit, or a Dutch roll outside its Level region.

Parameter boxes (:mod:`yawdamper.robust.box`)
    ParameterBox, PARAMETERS
Closed-loop pencils and their enclosures (:mod:`.family`, :mod:`.enclosure`)
    ClosedLoopFamily, CustomFamily, CellPiece, GainRange, resolve_damper, MatrixEnclosure, Coordinate,
    enclose
Certificates (:mod:`.lmi`, cvxpy + Clarabel, re-checked)
    LMICertificate, decay_certificate, nullspace_slack
Dutch roll region (:mod:`.modal`, Gershgorin discs with proved coupling bounds)
    ModalCertificate, modal_region_certificate, region_distance
Branch and bound (:mod:`.bnb`)
    CellResult, CertificateMap, certificate_map, map_family, sigma_from_t2, T2_LEVEL1_CLASS_III,
    DUTCH_ROLL_LEVEL1_CLASS_III_C
Which map decides each criterion (:mod:`.criteria`)
    CERTIFIED_BY, MapPlan, plan_maps, certify_design, deciding_map
Robust stability margin (:mod:`.margin`, in the manner of ``robstab``)
    RobustMargin, MarginStep, robust_margin, family_margin
Named uncertain parameters, LFTs (:mod:`.uncertain`, MATLAB ``ureal``/``umat``/``uss``)
    UReal, ULTIDyn, UMat, USS, block, inv, uss, tf, series, feedback, ureals_from_file
A model of your own in a file (:mod:`.model_file`; ``yawdamper robstab FILE``)
    ModelFile, load_model
Robust stability margin of any uncertain model (:mod:`.robstab`, D-G real mu without gridding)
    StabilityMargin, robstab, worst_decay
Fixity boundaries (plots, first cuts) (:mod:`.boundaries`)
    FixityBoundary, fixity_boundaries

Plots are in :mod:`yawdamper.plots.lmi` (``plot_certificate_map``).
"""

from .bnb import (
    DUTCH_ROLL_LEVEL1_CLASS_III_C,
    T2_LEVEL1_CLASS_III,
    CellResult,
    CertificateMap,
    certificate_map,
    map_family,
    sigma_from_t2,
)
from .boundaries import FixityBoundary, fixity_boundaries
from .box import PARAMETERS, ParameterBox
from .criteria import CERTIFIED_BY, MapPlan, certify_design, deciding_map, plan_maps
from .enclosure import Coordinate, MatrixEnclosure, enclose
from .family import CellPiece, ClosedLoopFamily, CustomFamily, GainRange, resolve_damper
from .lmi import LMICertificate, decay_certificate, nullspace_slack
from .margin import MarginStep, RobustMargin, family_margin, robust_margin
from .modal import ModalCertificate, modal_region_certificate, region_distance
from .model_file import ModelFile, load_model
from .robstab import StabilityMargin, robstab
from .uncertain import USS, ULTIDyn, UMat, UReal, block, feedback, inv, series, tf, ureals_from_file, uss
from .worstcase import worst_decay

__all__ = [
    "ParameterBox", "PARAMETERS", "ClosedLoopFamily", "CustomFamily", "CellPiece", "GainRange", "resolve_damper",
    "MatrixEnclosure",
    "Coordinate", "enclose", "LMICertificate", "decay_certificate", "nullspace_slack", "ModalCertificate",
    "modal_region_certificate", "region_distance",
    "CellResult", "CertificateMap", "certificate_map", "map_family", "sigma_from_t2", "T2_LEVEL1_CLASS_III",
    "DUTCH_ROLL_LEVEL1_CLASS_III_C", "FixityBoundary", "fixity_boundaries",
    "CERTIFIED_BY", "MapPlan", "plan_maps", "certify_design", "deciding_map",
    "MarginStep", "RobustMargin", "robust_margin", "family_margin",
    "UReal", "UMat", "USS", "block", "inv", "uss", "tf", "series", "feedback", "StabilityMargin", "robstab",
    "worst_decay", "ureals_from_file", "ModelFile", "load_model", "ULTIDyn",
]

from ..limits import check_exports  # noqa: E402

check_exports(globals(), __all__)  # every exported function checks its arguments' types (InputError)
