; A durative action whose duration is negative: refused at load, naming the action.
(define (domain negative_duration)
  (:requirements :strips :typing :durative-actions)
  (:types robot)
  (:predicates (rested ?r - robot))
  (:durative-action rest
    :parameters (?r - robot)
    :duration (= ?duration -5)
    :condition (and)
    :effect (at end (rested ?r))))
