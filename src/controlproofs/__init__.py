"""controlproofs: derive a control lecture's proofs with SymPy and check them by simulation.

The pipeline: a :class:`Plant` and a :class:`Law` make a :class:`ClosedLoop` (:func:`close_loop`);
analyses (``derive_*``, ``bound_*``, ``reduce_*``) return results with their proof steps;
:func:`make_claim` binds a statement and its quantities to a symbolic and a numeric check;
:func:`check_claim` returns a :class:`Verdict`. Claims are found by id with :func:`find_claims`.

>>> import controlproofs as cp
>>> verdict = cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), draws=2)
>>> verdict.passed, verdict.symbolic.value, verdict.numeric.status.value
(True, 'proved', 'passed')

Importing the package is cheap: each name is imported from its module on first use (PEP 562), so
``controlproofs list`` and the cached notes build never load SciPy or matplotlib. ``Plant`` and
``ClosedLoop`` are handed out by :mod:`controlproofs.bridge`, which adds its conversions to them
as methods (the model itself does not know the bridge).
"""

from __future__ import annotations

import importlib
import sys

__version__ = "0.1.0"

_EXPORTS = {
    ".analysis.audit": ("AuditEntry", "audit_decreasing", "audit_equal", "audit_holds_at", "audit_smaller",),
    ".analysis.actuator": ("derive_delay_limit", "derive_saturated_high_gain", "saturate",),
    ".analysis.bounds": ("bound_ultimate", "bound_ultimate_lyapunov",),
    ".analysis.coordinates": ("derive_energy", "derive_limits", "derive_modal_coordinates", "derive_polar",
                              "rate_along",),
    ".bridge": ("ClosedLoop", "Plant", "close_loop", "compensator", "dc_gain", "feedback", "parallel", "pid", "plant_from_state_space",
                "plant_from_transfer_function", "series", "state_space", "to_control", "transfer_function",),
    ".analysis.linear": ("classify_stability", "derive_characteristic_polynomial", "derive_eigenvalue_series",
                         "derive_eigenvalues", "derive_hurwitz", "derive_second_order_form", "routh_array", "s",),
    ".analysis.operating": ("operating_point",),
    ".analysis.signals": ("derive_noise_through_law", "sinusoid_amplitude",),
    ".analysis.sliding": ("cite_condition", "derive_equivalent_control", "derive_reaching", "derive_sliding_set",),
    ".analysis.switching": ("derive_convergence_time", "derive_half_turn",),
    ".analysis.reduction": ("derive_error_order", "derive_feedforward", "derive_free_response", "derive_peak",
                            "initial_value", "reduce_singular_perturbation",),
    ".analysis.margins": ("derive_gang_of_four", "derive_margins", "derive_sensitivity_peak",),
    ".analysis.response": ("derive_second_order_step", "derive_steady_state_errors",),
    ".analysis.result": ("Result",),
    ".analysis.tuning": ("derive_lambda_tuning", "derive_pole_placement", "derive_step_tangent", "derive_ultimate_gain",
                         "ziegler_nichols", "ziegler_nichols_step",),
    ".analysis.steady": ("derive_amplitude", "derive_equilibrium", "derive_transfer",),
    ".checks": ("CharacteristicPolynomial", "Conserved", "ControlBound", "ConvergenceCondition",
                "ConvergenceTime", "CrossingRatio", "DecayRate", "DelayStability", "DifferentiatedNoise",
                "EigenvalueSeries", "Eigenvalues", "EquivalentControl", "FinalValue", "FrequencyResponse", "InitialControl",
                "LayerInvariance", "LyapunovRadius", "Margin", "MarginRequirement", "MatchesTrajectory", "Measurement", "ModalCoordinate", "NumericCheck", "Outperforms",
                "Peak", "Period", "RateAlongFlow", "ReachTime", "ReducedSolution", "SecondOrderParameter", "SensitivityPeak", "SinusoidalResponse",
                "SlidingLimit", "StabilityCondition", "StepFigure", "SteadyAmplitude", "SufficientCondition",
                "TikhonovSlope", "UltimateBound", "UltimateGain", "VanishingAfterLayer",),
    ".checks.frequency": ("loop_margins",),
    ".checks.response": ("step_figures",),
    ".claims": ("Claim", "Parameter", "Verdict", "check_claim", "make_claim", "quantity",),
    ".answers": ("AnswerVerdict", "Grade", "Kind", "Numeric", "check_answer",),
    ".errors": ("DerivationError", "ExpressionError", "InputError", "ModelError", "SimulationError",),
    ".expressions": ("parse_expression",),
    ".exercises": ("Design", "Exercise", "design_feedback", "design_from", "draw_variant", "judge_design",
                   "read_assignment", "variant_claim",),
    ".policy": ("Level", "Policy", "feedback_text",),
    ".model": ("Law", "Step", "delayed", "rate", "t",),
    ".portraits": ("ErrorSweep", "LinePlot", "PhasePortrait", "PoleLocus", "TimeResponses", "compare_responses",
                   "derived_curves", "error_sweep", "figure", "figure_names", "get_figure", "phase_portrait",
                   "pole_locus", "steady_amplitude", "time_responses",),
    ".frequency_figures": ("bode_figures", "gang_of_four_figure", "nyquist_figure",),
    ".registry": ("add_derivations", "all_claims", "claim", "claim_ids", "find_claims", "get_claim",),
    ".prose": ("ProseError", "maths",),
    ".outline": ("topics",),
    ".simulation": ("Trajectory", "simulate", "simulate_fixed_step", "simulate_loop", "simulate_switching",
                    "simulate_unsolved",),
    ".symbolic": ("Comparison", "Symbolic",),
}

_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module 'controlproofs' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value
    if "IPython" in sys.modules and "controlproofs.views" not in sys.modules:
        importlib.import_module(".views", __name__)  # a notebook: claims and verdicts display themselves
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
