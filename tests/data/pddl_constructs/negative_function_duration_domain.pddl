; A duration read from a function: the problem gives it a negative value.
(define (domain negative_function_duration)
  (:requirements :strips :typing :durative-actions :numeric-fluents)
  (:types robot)
  (:predicates (rested ?r - robot))
  (:functions (rest_time ?r - robot))
  (:durative-action rest
    :parameters (?r - robot)
    :duration (= ?duration (rest_time ?r))
    :condition (and)
    :effect (at end (rested ?r))))
