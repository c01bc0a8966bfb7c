"""Exercises from the claims: every student their own numbers (:mod:`.variants`), each variant's
answer key derived and checked as every claim is, each student's answer judged against their own
variant; design questions judged by derivation and simulation (:mod:`.design`); an assignment's
sheets (:mod:`.sheets`); Gradescope's autograder over them is :mod:`controlproofs.autograder`."""

from .assignment import Assignment, assignment_from, read_assignment
from .design import Design, DesignVerdict, Requirement, design_feedback, design_from, judge_design
from .variants import Exercise, Variant, check_key, class_variants, draw_variant, judge_variant, variant_claim

__all__ = ["Assignment", "assignment_from", "read_assignment", "Design", "DesignVerdict", "Requirement",
           "design_feedback", "design_from",
           "judge_design", "Exercise", "Variant", "check_key", "class_variants",
           "draw_variant", "judge_variant", "variant_claim"]
