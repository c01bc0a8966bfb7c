"""Numeric checks: measure a quantity by simulation and compare a candidate with it.

:mod:`.base` states the contract; :mod:`.smooth` holds the checks of smooth loops,
:mod:`.orbits` those along planar trajectories, :mod:`.switching` those of sign-based laws,
:mod:`.frequency` the frequency response of a channel, the margins and the sensitivity peak of
the loop, :mod:`.requirements` a design requirement on a margin, :mod:`.response` the figures of a
simulated step, :mod:`.tuning` the ultimate gain.
"""

from .actuators import ControlBound, DelayStability, EquivalentControl, LayerInvariance, ReachTime
from .asymptotic import EigenvalueSeries, InitialControl, ReducedSolution, TikhonovSlope, VanishingAfterLayer
from .base import Measurement, NumericCheck
from .frequency import FrequencyResponse, Margin, SensitivityPeak
from .requirements import MarginRequirement
from .response import Outperforms, SinusoidalResponse, StepFigure
from .orbits import Conserved, DifferentiatedNoise, ModalCoordinate, Period, RateAlongFlow, SecondOrderParameter
from .smooth import (CharacteristicPolynomial, DecayRate, Eigenvalues, FinalValue, LyapunovRadius, MatchesTrajectory,
                     Peak, StabilityCondition, SteadyAmplitude, UltimateBound)
from .tuning import UltimateGain
from .switching import ConvergenceCondition, ConvergenceTime, CrossingRatio, SlidingLimit, SufficientCondition

__all__ = ["ControlBound", "DelayStability", "EigenvalueSeries", "EquivalentControl", "InitialControl",
           "LayerInvariance", "ReachTime", "TikhonovSlope", "VanishingAfterLayer", "CharacteristicPolynomial", "Conserved", "ConvergenceCondition", "ConvergenceTime", "CrossingRatio",
           "DecayRate", "DifferentiatedNoise", "Eigenvalues", "FinalValue", "FrequencyResponse", "LyapunovRadius", "Margin",
           "MarginRequirement",
           "MatchesTrajectory",
           "Measurement", "ModalCoordinate", "NumericCheck", "Outperforms", "Peak", "Period", "RateAlongFlow", "ReducedSolution",
           "SecondOrderParameter", "SensitivityPeak", "SinusoidalResponse", "SlidingLimit", "StabilityCondition", "StepFigure", "SteadyAmplitude",
           "SufficientCondition",
           "UltimateBound", "UltimateGain"]
