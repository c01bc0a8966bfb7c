"""controlproofs: derive a control lecture's proofs with SymPy and check them by simulation.

The pipeline: a :class:`Plant` and a :class:`Law` make a :class:`ClosedLoop` (:func:`close_loop`);
analyses (``derive_*``, ``bound_*``, ``reduce_*``) return results with their proof steps;
:func:`make_claim` binds a statement and its quantities to a symbolic and a numeric check;
:func:`check_claim` returns a :class:`Verdict`. Claims are found by id with :func:`find_claims`.

>>> import controlproofs as cp
>>> verdict = cp.check_claim(cp.get_claim("first-order/p/ultimate-bound"), draws=2)
>>> verdict.passed, verdict.symbolic.value, verdict.numeric.status.value
(True, 'proved', 'passed')
"""

from .analysis.audit import AuditEntry, audit_decreasing, audit_equal, audit_holds_at, audit_smaller
from .analysis.actuator import derive_delay_limit, derive_saturated_high_gain, saturate
from .analysis.bounds import bound_ultimate, bound_ultimate_lyapunov
from .analysis.coordinates import derive_energy, derive_limits, derive_modal_coordinates, derive_polar, rate_along
from .analysis.linear import (classify_stability, derive_characteristic_polynomial, derive_eigenvalue_series,
                              derive_eigenvalues, derive_hurwitz, derive_second_order_form, routh_array, s)
from .analysis.signals import derive_noise_through_law, sinusoid_amplitude
from .analysis.sliding import cite_condition, derive_equivalent_control, derive_reaching, derive_sliding_set
from .analysis.switching import derive_convergence_time, derive_half_turn
from .analysis.reduction import (derive_error_order, derive_feedforward, derive_free_response, derive_peak, initial_value,
                                 reduce_singular_perturbation)
from .analysis.result import Result
from .analysis.steady import derive_amplitude, derive_equilibrium, derive_transfer
from .checks import (ControlBound, DelayStability, EigenvalueSeries, EquivalentControl, InitialControl,
                     LayerInvariance, ReachTime, TikhonovSlope, VanishingAfterLayer, CharacteristicPolynomial, Conserved, ConvergenceCondition, ConvergenceTime, CrossingRatio,
                     DecayRate, DifferentiatedNoise, Eigenvalues, FinalValue, LyapunovRadius, MatchesTrajectory,
                     ModalCoordinate, NumericCheck, Peak, Period, RateAlongFlow, ReducedSolution, SecondOrderParameter,
                     SlidingLimit, StabilityCondition, SteadyAmplitude, SufficientCondition, UltimateBound)
from .claims import Claim, Grade, Kind, Numeric, Parameter, Verdict, check_answer, check_claim, make_claim, quantity
from .errors import DerivationError, ExpressionError, InputError, ModelError, SimulationError
from .expressions import parse_expression
from .model import ClosedLoop, Law, Plant, Step, close_loop, delayed, rate, t
from .portraits import (ErrorSweep, PhasePortrait, PoleLocus, TimeResponses, error_sweep, figure, figure_names,
                        get_figure, phase_portrait, pole_locus, time_responses)
from .registry import all_claims, claim, claim_ids, find_claims, get_claim
from .simulation import Trajectory, simulate, simulate_fixed_step, simulate_switching, simulate_unsolved
from .symbolic import Comparison, Symbolic

__version__ = "0.1.0"
