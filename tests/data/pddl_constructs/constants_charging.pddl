; Fragment 2 of 2: charging, only at the constant `dock` of the navigation fragment; it also
; declares a constant of its own, `tiago`, that the problem does not list.
(define (domain constants_charging)
  (:requirements :strips :typing)
  (:types robot)
  (:constants tiago - robot)
  (:predicates (charged ?r - robot))
  (:action charge
    :parameters (?r - robot)
    :precondition (robot_at ?r dock)
    :effect (charged ?r)))
