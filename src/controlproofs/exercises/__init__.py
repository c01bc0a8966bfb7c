"""Exercises from the claims: every student their own numbers (:mod:`.variants`), each variant's
answer key derived and checked as every claim is, and each student's answer judged against their
own variant."""

from .assignment import Assignment, assignment_from, read_assignment
from .variants import Exercise, Variant, check_key, class_variants, draw_variant, judge_variant, variant_claim

__all__ = ["Assignment", "assignment_from", "read_assignment", "Exercise", "Variant", "check_key", "class_variants", "draw_variant", "judge_variant", "variant_claim"]
